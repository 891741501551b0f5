//! A scene written the new way, in this one file: it implements `Scene` (its settings, its
//! needs, its drawing) and the planner computes what it needs and nothing else, sharing runs
//! with the registered figures. (A figure of the tool adds one line to `scene::REGISTRY`
//! besides its file, so that `pipeline.toml` can name it.)

#[macro_use]
mod common;

use mikado::pipeline::config::PipelineFile;
use mikado::pipeline::execute;
use mikado::pipeline::plan::{Plan, StageId};
use mikado::pipeline::store::Store;
use mikado::scene::{
    canonical, load_series, Context, Input, Need, Rendered, Scene, SceneError, Window,
};
use serde::Serialize;
use std::path::Path;
use std::sync::Arc;

const PROFILE: &str = concat!(
    tiny_profile!(),
    r#"
[profiles.tiny.figures.fig2]
density = 8.0
kappas = [1e-3]
"#
);

/// The ensemble mean shear stress of one point to a strain, as a table.
#[derive(Debug, Serialize)]
struct StressTable {
    density: f64,
    kappa: f64,
    gamma_max: f64,
}

impl Scene for StressTable {
    fn name(&self) -> &'static str {
        "stress_table"
    }
    fn section(&self) -> String {
        canonical(self)
    }
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let w = Window::Until(self.gamma_max);
        vec![Need::series(
            "main",
            ctx.length,
            self.density,
            self.kappa,
            w,
        )]
    }
    fn render(&self, inputs: &[Input], _: &Path) -> Result<Rendered, SceneError> {
        let l = load_series(inputs[0].dir).map_err(|e| SceneError::new("stress_table", e))?;
        let mut csv = String::from("gamma,sigma_s\n");
        for r in &l.rows {
            let s = r.mean[mikado::collapse::Obs::SigmaS.index()].unwrap_or(f64::NAN);
            csv.push_str(&format!("{:e},{s:e}\n", r.gamma));
        }
        Ok(Rendered {
            files: vec![("stress_table.csv".into(), csv)],
            summary: format!("{} strains", l.rows.len()),
        })
    }
}

#[test]
fn a_scene_outside_the_registry_is_planned_drawn_and_shares_the_runs_it_can() {
    let file = PipelineFile::parse(PROFILE, Path::new("scene.toml")).unwrap();
    let p = &file.profiles["tiny"];
    let fig2 = p.scenes("profiles.tiny").unwrap().remove(0);
    let table: Arc<dyn Scene> = Arc::new(StressTable {
        density: 8.0,
        kappa: 1e-3,
        gamma_max: 0.01,
    });
    // Alone: four runs (seeds 1, 2, each sheared both ways) to 1e-2, the grid's first 3
    // strains.
    let alone = Plan::of_scenes(p, std::slice::from_ref(&table), false);
    let runs = |plan: &Plan| -> Vec<String> {
        plan.stage_tasks(StageId::Shear)
            .into_iter()
            .map(|i| plan.tasks[i].label.clone())
            .collect()
    };
    let r = runs(&alone);
    assert_eq!(r.len(), 4, "{r:#?}");
    assert!(r.iter().all(|l| l.contains("(3 strains)")), "{r:#?}");
    // With Fig. 2 (the same networks and kappa to 0.1): the same four runs, to the end.
    let both = Plan::of_scenes(p, &[fig2, table.clone()], false);
    let r = runs(&both);
    assert_eq!(r.len(), 4, "{r:#?}");
    assert!(r.iter().all(|l| l.contains("(5 strains)")), "{r:#?}");
    // Drawn: its own strains only, from those longer runs.
    let root = std::env::temp_dir().join(format!("mikado-scene-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let store = Store::new(&root);
    let out = execute(&both, &store, 2, &|_| {});
    assert_eq!(out.failed(), 0);
    let i = both
        .tasks
        .iter()
        .position(|t| t.label == "stress_table")
        .unwrap();
    let m = out.manifests[i].as_ref().unwrap();
    let text = std::fs::read_to_string(store.dir("plot", &m.key).join("stress_table.csv")).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 3, "{text}");
    // sigma_S rises with the strain, linearly at first.
    let s: Vec<f64> = rows
        .iter()
        .map(|r| r.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(s[0] > 0.0 && s[1] > s[0] && s[2] > s[1], "{s:?}");
    let _ = std::fs::remove_dir_all(&root);
}

//! `mikado bench`: network generation, speed against accuracy of the minimizers on one
//! strain step (`step`), whole shear runs (`shear`), and the cost of each counted
//! operation (`costs`, the weights of the deterministic work unit).

pub mod costs;
pub mod shear;
pub mod stability;
pub mod step;

use crate::stage::{Built, Stage};
pub use costs::measure_costs;
pub use shear::{run_shear_bench, ShearBenchParams, ShearBenchRow};
use std::path::Path;
pub use step::{run_bench, BenchParams, BenchRow, BenchSpec, Reference, RowMark};

/// Peak resident memory of this process in bytes (Linux), if known.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// One generate timing: build in memory, then write the CSV directory.
#[derive(Clone, Debug)]
pub struct GenerateTiming {
    pub width: f64,
    pub density: f64,
    pub filaments: u64,
    pub nodes: usize,
    pub generate_seconds: f64,
    pub write_seconds: f64,
    /// Peak resident memory of the process so far (monotone; sizes run smallest first).
    pub peak_rss_bytes: Option<u64>,
}

/// The sizes of the generation benchmark: W = 7 at L/l_c = 15 and 60, W = 30 at L/l_c = 30.
pub const GENERATE_SIZES: [(f64, f64); 3] = [(7.0, 15.0), (7.0, 60.0), (30.0, 30.0)];

/// Time `generate` and `write_dir` for each (W, L/l_c) with L = 1, seed 1, writing into
/// `scratch` (removed afterwards).
pub fn bench_generate(
    sizes: &[(f64, f64)],
    scratch: &std::path::Path,
) -> Result<Vec<GenerateTiming>, Box<dyn std::error::Error>> {
    use crate::network::generate::{generate, GenerateParams};
    use crate::network::io::{write_dir, NetworkMeta};
    use std::time::Instant;
    let mut out = Vec::new();
    for &(width, density) in sizes {
        let p = GenerateParams {
            width,
            length: 1.0,
            density,
            seed: 1,
            midpoints: 1,
            merge_tolerance: GenerateParams::default_merge_tolerance(1.0),
        };
        let t = Instant::now();
        let (net, report) = generate(&p)?;
        let generate_seconds = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let dir = scratch.join(format!("w{width}-d{density}"));
        write_dir(&dir, &net, &NetworkMeta::new(&p, &report, &net))?;
        let write_seconds = t.elapsed().as_secs_f64();
        std::fs::remove_dir_all(&dir)?;
        out.push(GenerateTiming {
            width,
            density,
            filaments: report.filaments_kept,
            nodes: net.nodes.len(),
            generate_seconds,
            write_seconds,
            peak_rss_bytes: peak_rss_bytes(),
        });
    }
    Ok(out)
}

/// Reset the peak resident memory of this process (Linux: `clear_refs` 5), so that the next
/// `peak_rss_bytes` is the peak of what follows. False where not supported.
pub fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// A benchmark artifact that could not be built: its network could not be read, or its rows
/// not written.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Network(#[from] crate::network::io::NetworkIoError),
    #[error(transparent)]
    Write(#[from] crate::hash::FileError),
}

/// The version of the `bench` stage, both kinds of its artifacts (Fig. 6's benchmarks and
/// Fig. 8's stability maps). 4 and 5: the trust region's gradient judgement at the energy's
/// round-off (as the shear stage's 6 and 7).
const BENCH_VERSION: u32 = 5;

/// The `bench` stage's artifact of Fig. 6: `bench.csv`, the minimizers against one another
/// on the network of the one input.
pub struct BenchStage;

impl Stage for BenchStage {
    const NAME: &'static str = "bench";
    const VERSION: u32 = BENCH_VERSION;
    type Params = BenchSpec;
    type Error = BuildError;
    fn build(
        spec: &BenchSpec,
        inputs: &[Built],
        out: &Path,
        _log: &dyn Fn(&str),
    ) -> Result<String, BuildError> {
        let stored = crate::network::io::read_dir(inputs[0].dir)?;
        let (rows, _refs) = run_bench(&stored.net, &spec.params(), |_| {});
        crate::hash::write_rows(&out.join("bench.csv"), &rows)?;
        let ends: Vec<_> = rows.iter().filter(|r| r.mark == RowMark::End).collect();
        let converged = ends.iter().filter(|r| r.termination.converged()).count();
        Ok(format!(
            "{} rows, {converged} of {} runs converged",
            rows.len(),
            ends.len()
        ))
    }
}

/// The `bench` stage's artifact of Fig. 8: `stability.csv`, the stability map on the
/// network of the one input.
pub struct StabilityStage;

impl Stage for StabilityStage {
    const NAME: &'static str = "bench";
    const VERSION: u32 = BENCH_VERSION;
    type Params = stability::StabilitySpec;
    type Error = BuildError;
    fn build(
        spec: &stability::StabilitySpec,
        inputs: &[Built],
        out: &Path,
        _log: &dyn Fn(&str),
    ) -> Result<String, BuildError> {
        let stored = crate::network::io::read_dir(inputs[0].dir)?;
        let cells = stability::run_stability(&stored.net, spec, |_| {});
        crate::hash::write_rows(&out.join("stability.csv"), &cells)?;
        let failed = cells.iter().filter(|c| !c.termination.converged()).count();
        Ok(format!("{} cells, {failed} not converged", cells.len()))
    }
}

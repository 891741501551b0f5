//! A scene's own resolution: `midpoints = m` in a figure's section runs its series on
//! networks of m midpoints per inter-crosslink segment instead of the profile's, so that
//! each scene is modelled as finely as what it measures needs (Fig. 9 says how fine) and
//! no finer. The same seed gives the same filaments and crosslinks at every resolution.

use super::check::refuse;
use super::fig9::MAX_MIDPOINTS;
use super::{Context, Input, Need, Refusal, Rendered, Scene, SceneError};
use std::path::Path;

/// A scene whose series are at `midpoints`.
#[derive(Debug)]
pub struct AtMidpoints {
    pub inner: Box<dyn Scene>,
    pub midpoints: u32,
}

impl Scene for AtMidpoints {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn section(&self) -> String {
        format!("{}midpoints = {}\n", self.inner.section(), self.midpoints)
    }
    fn needs(&self, ctx: &Context) -> Vec<Need> {
        let m = self.midpoints;
        self.inner
            .needs(ctx)
            .into_iter()
            .map(|n| n.at_midpoints(m))
            .collect()
    }
    fn judges(&self) -> bool {
        self.inner.judges()
    }
    fn own_seeds(&self) -> &[u64] {
        self.inner.own_seeds()
    }
    fn render(&self, inputs: &[Input], out: &Path) -> Result<Rendered, SceneError> {
        self.inner.render(inputs, out)
    }
}

/// The section without its `midpoints` key, and the resolution it asks for (None: the
/// profile's). `at`: the section's key, for errors.
pub fn split(v: &toml::Value, at: &str) -> Result<(toml::Value, Option<u32>), Refusal> {
    let mut v = v.clone();
    let Some(t) = v.as_table_mut() else {
        return Ok((v, None));
    };
    let Some(m) = t.remove("midpoints") else {
        return Ok((v, None));
    };
    let expected = format!(
        "an integer from 1 to {MAX_MIDPOINTS}: the midpoints per inter-crosslink segment of this figure's networks"
    );
    match m.as_integer() {
        Some(m) if (1..=i64::from(MAX_MIDPOINTS)).contains(&m) => Ok((v, Some(m as u32))),
        _ => Err(refuse(format!("{at}.midpoints"), &expected, m.to_string())),
    }
}

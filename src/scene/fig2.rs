//! Fig. 2: sigma_S and sigma_N against gamma, one density, several kappa.

use super::by_kappa::{self, ByKappaSettings};
use super::{Context, Kind, Refusal, Scene};
use crate::plot::figures;
use crate::verify::Source;

/// The section `[profiles.P.figures.fig2]`.
pub type Fig2 = ByKappaSettings;

pub const KIND: Kind = Kind {
    name: "fig2",
    parse,
    resolved: true,
    reads: &[Source::Stresses],
};

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    by_kappa::parse(v, ctx, at, (KIND.name, Source::Stresses, figures::fig2))
}

//! Fig. 4: sigma_N against sigma_S, both over G_AFF, one density, several kappa.

use super::by_kappa::{self, ByKappaSettings};
use super::{Context, Kind, Refusal, Scene};
use crate::plot::figures;
use crate::verify::Source;

/// The section `[profiles.P.figures.fig4]`.
pub type Fig4 = ByKappaSettings;

pub const KIND: Kind = Kind {
    name: "fig4",
    parse,
    resolved: true,
    reads: &[Source::NormalVsShear],
};

fn parse(v: &toml::Value, ctx: &Context, at: &str) -> Result<Box<dyn Scene>, Refusal> {
    by_kappa::parse(
        v,
        ctx,
        at,
        (KIND.name, Source::NormalVsShear, figures::fig4),
    )
}

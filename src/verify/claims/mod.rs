//! One unit per claim family; each claim is a function of the `Data`, returning its `Claim`.

mod finite_size;
mod normal_stress;
mod onset;
mod per_network;
mod ratio;
mod revised;
mod small_sample;
mod small_strain;

pub(crate) use finite_size::{claim11_disjoint_scale, claim1_disjoint_scale};
pub(crate) use normal_stress::{claim1, claim11, claim2, claim3};
pub(crate) use onset::{claim10, claim12, claim8, claim9};
pub(crate) use per_network::{claim10_density_trend, claim8_onset_law};
pub(crate) use ratio::{claim6, claim7};
#[cfg(test)]
pub(crate) use ratio::{log_slope, log_slope_se};
pub(crate) use revised::{claim10_revised, claim3_revised, claim8_revised, claim9_revised};
pub(crate) use small_sample::claim3_small_sample;
pub(crate) use small_strain::{claim4, claim5};

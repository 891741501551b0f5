//! The readings judged out of sample: networks of seeds the profile's other scenes never run,
//! declared in `pipeline.toml` before they were computed, each sheared by +gamma and by
//! -gamma and symmetrized. Each set is a table scene of its own, judging the claims it was
//! declared for on its networks alone (`NAME.md`, `NAME.csv`), with each network's own steps
//! (`NAME_networks.csv`) for a referee:
//!
//! - [`onsets`] (`out_of_sample`): claims 8 and 10, the onsets, at one kappa by density;
//! - [`curves`] (`out_of_sample_curves`): claims 3 and 9, whole curves at several kappa.

pub mod curves;
pub mod onsets;
mod set;

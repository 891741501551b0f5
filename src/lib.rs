//! mikado: 2D crosslinked stiff-filament (Mikado) networks under simple shear, after
//! Conti & MacKintosh, PRL 2009.
//!
//! Stages, bottom to top (dependencies point one way):
//! `geom` -> `network` (generate, prune, refine, CSV) -> `energy` (paper Eqs. 1-2) ->
//! `minimize` (CG, FIRE, L-BFGS, Newton) -> `shear` (strain schedule) -> `observe`
//! (stresses, moduli, B) -> `collapse` -> `plot` (SVG) and `verify` (the paper's claims).
//! `hash` holds content hashes and atomic writes, `choice` the named values of settings.
//! See ARCHITECTURE.md for the map and its invariants.

pub mod bench;
pub mod choice;
pub mod collapse;
pub mod energy;
pub mod geom;
pub mod hash;
pub mod minimize;
pub mod network;
pub mod pipeline;
pub mod plot;
pub mod scene;
pub mod shear;
pub mod verify;

//! mikado: 2D crosslinked stiff-filament (Mikado) networks under simple shear, after
//! Conti & MacKintosh, PRL 2009.
//!
//! Layers, bottom to top: `geom`, `hash`, `choice`, `stage`, `minimize`, `network`, `energy`,
//! `shear`, `bench`, `collapse`, `plot`, `verify`, `scene`, `pipeline` (no module imports
//! one after it; `tests/layers.rs` checks it, and that this list is ARCHITECTURE.md's).
//! The pipeline's stages: generate (`network`) -> shear (`energy`, `minimize`, `shear`) ->
//! observe and collapse (`collapse`) -> plot (`plot`, `scene`) -> verify (`verify`).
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
pub mod stage;
pub mod verify;

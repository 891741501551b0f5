//! The claims table: every claim of the paper (Conti & MacKintosh, PRL 2009) that `verify`
//! judges, one entry each: the sentence it tests (verbatim but for LaTeX markup) and where
//! it stands, and its readings, the registered one first and its revisions after it, each a
//! function of the data. Claim 12 goes beyond the paper. Adding a claim or a reading is an
//! entry here and its function in `claims/`; the thresholds it reads are listed in
//! `thresholds!` (mod.rs).

use super::claims::*;
use super::{Claim, Data};

/// One claim of the table.
pub(crate) struct Entry {
    pub(crate) id: u32,
    /// The sentence of the paper it tests.
    pub(crate) sentence: &'static str,
    /// Where in the paper it stands.
    pub(crate) place: &'static str,
    /// Its readings: the registered one, then each revision, in the order of the rows.
    pub(crate) readings: &'static [fn(&Data) -> Claim],
}

/// Every claim, by id.
pub(crate) const CLAIMS: &[Entry] = &[
    Entry {
        id: 1,
        sentence: "In all cases, we find that such networks develop normal stresses that are both negative and of magnitude comparable to the corresponding shear stress.",
        place: "abstract",
        readings: &[claim1, claim1_disjoint_scale],
    },
    Entry {
        id: 2,
        sentence: "As the filaments become softer to bending, we observe a peak, with normal stresses exceeding shear stresses for small strains.",
        place: "main text, on Fig. 5",
        readings: &[claim2],
    },
    Entry {
        id: 3,
        sentence: "The shear stress increases with increasing kappa while the magnitude of the normal component exhibits the opposite trend.",
        place: "main text, on Fig. 2",
        readings: &[claim3, claim3_revised, claim3_small_sample],
    },
    Entry {
        id: 4,
        sentence: "Here, G_0 grows linearly with kappa for soft filaments and saturates to G_AFF for stiff ones; G_0/G_AFF also increases with density.",
        place: "Fig. 3 caption, inset of (a)",
        readings: &[claim4],
    },
    Entry {
        id: 5,
        sentence: "For stiff filaments, sigma_N ~ gamma^2 ~ sigma_S^2 over a large initial stress region. For softer filaments this region becomes smaller so that on this linear scale it appears that sigma_N ~ sigma_S.",
        place: "Fig. 4 caption",
        readings: &[claim5],
    },
    Entry {
        id: 6,
        sentence: "On decreasing kappa a peak grows, becoming more pronounced and moving to smaller strain.",
        place: "Fig. 5 caption",
        readings: &[claim6],
    },
    Entry {
        id: 7,
        sentence: "For large strain the curves depend weakly on kappa, showing a regime dominated by stretching only.",
        place: "Fig. 5 caption",
        readings: &[claim7],
    },
    Entry {
        id: 8,
        sentence: "We see that the onset of significant buckling, indeed, coincides with the onset of nonlinearities in the rheology.",
        place: "main text, on Fig. 3; the caption: 'Together with the insets in (b) and (c), this shows that the onset of nonlinearity coincides with the buckling transition.'",
        readings: &[claim8, claim8_revised, claim8_onset_law],
    },
    Entry {
        id: 9,
        sentence: "By plotting both B and -sigma_N/sigma_S versus sigma_S/kappa, we see collapse of the curves for various kappa (see insets), consistent with the dominant role of buckling in controlling the development of large normal stresses.",
        place: "main text, on Fig. 3; the next sentence: B for various L/l_c collapses against sigma_S l_c^3",
        readings: &[claim9, claim9_revised],
    },
    Entry {
        id: 10,
        sentence: "the characteristic strain for the onset of negative normal stress increases with network concentration, in contrast with the prediction for thermal networks.",
        place: "main text, last paragraph",
        readings: &[claim10, claim10_revised, claim10_density_trend],
    },
    Entry {
        id: 11,
        sentence: "For an ensemble-averaged network with isotropically oriented filaments, the normal response must, by symmetry, be an even function of the shear deformation. Finite size effects, however, result in a small violation of this for any specific network studied.",
        place: "main text, on Fig. 2",
        readings: &[claim11, claim11_disjoint_scale],
    },
    Entry {
        id: 12,
        sentence: "none: beyond the paper (Head, Levine & MacKintosh, PRL 2003); the nearest: 'G_0 propto kappa for floppy filaments, while G_0 saturates to G_AFF for stiff filaments (inset) or high densities.'",
        place: "main text, on Fig. 3a",
        readings: &[claim12],
    },
];

/// The sentence claim `id` tests and where it stands ("" for an unknown claim).
pub fn sentence(id: u32) -> (&'static str, &'static str) {
    CLAIMS
        .iter()
        .find(|c| c.id == id)
        .map_or(("", ""), |c| (c.sentence, c.place))
}

#[cfg(test)]
#[path = "table_tests.rs"]
mod tests;

//! The sentence of the paper (Conti & MacKintosh, PRL 2009) each claim tests, verbatim but
//! for LaTeX markup, and where it stands. Claim 12 goes beyond the paper.

/// (claim, sentence, where in the paper).
pub const SENTENCES: &[(u32, &str, &str)] = &[
    (1, "In all cases, we find that such networks develop normal stresses that are both negative and of magnitude comparable to the corresponding shear stress.", "abstract"),
    (2, "As the filaments become softer to bending, we observe a peak, with normal stresses exceeding shear stresses for small strains.", "main text, on Fig. 5"),
    (3, "The shear stress increases with increasing kappa while the magnitude of the normal component exhibits the opposite trend.", "main text, on Fig. 2"),
    (4, "Here, G_0 grows linearly with kappa for soft filaments and saturates to G_AFF for stiff ones; G_0/G_AFF also increases with density.", "Fig. 3 caption, inset of (a)"),
    (5, "For stiff filaments, sigma_N ~ gamma^2 ~ sigma_S^2 over a large initial stress region. For softer filaments this region becomes smaller so that on this linear scale it appears that sigma_N ~ sigma_S.", "Fig. 4 caption"),
    (6, "On decreasing kappa a peak grows, becoming more pronounced and moving to smaller strain.", "Fig. 5 caption"),
    (7, "For large strain the curves depend weakly on kappa, showing a regime dominated by stretching only.", "Fig. 5 caption"),
    (8, "We see that the onset of significant buckling, indeed, coincides with the onset of nonlinearities in the rheology.", "main text, on Fig. 3; the caption: 'Together with the insets in (b) and (c), this shows that the onset of nonlinearity coincides with the buckling transition.'"),
    (9, "By plotting both B and -sigma_N/sigma_S versus sigma_S/kappa, we see collapse of the curves for various kappa (see insets), consistent with the dominant role of buckling in controlling the development of large normal stresses.", "main text, on Fig. 3; the next sentence: B for various L/l_c collapses against sigma_S l_c^3"),
    (10, "the characteristic strain for the onset of negative normal stress increases with network concentration, in contrast with the prediction for thermal networks.", "main text, last paragraph"),
    (11, "For an ensemble-averaged network with isotropically oriented filaments, the normal response must, by symmetry, be an even function of the shear deformation. Finite size effects, however, result in a small violation of this for any specific network studied.", "main text, on Fig. 2"),
    (12, "none: beyond the paper (Head, Levine & MacKintosh, PRL 2003); the nearest: 'G_0 propto kappa for floppy filaments, while G_0 saturates to G_AFF for stiff filaments (inset) or high densities.'", "main text, on Fig. 3a"),
];

/// The sentence claim `id` tests and where it stands ("" for an unknown claim).
pub fn of(id: u32) -> (&'static str, &'static str) {
    SENTENCES
        .iter()
        .find(|s| s.0 == id)
        .map_or(("", ""), |s| (s.1, s.2))
}

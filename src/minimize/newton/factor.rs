//! The sparse Cholesky factorization of Newton's methods: one symbolic factorization per
//! sparsity pattern (faer, supernodal, AMD or a given ordering) and, per iteration, the
//! numerical factorization of the matrix gathered into the factor's order.

use crate::minimize::HessianPattern;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::supernodal::factorize_supernodal_numeric_llt;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// The symbolic factorization of one pattern, and the numerical factor of the last matrix
/// factorized with it.
pub(super) struct Symbolic {
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    pub(super) chol: SymbolicCholesky<usize>,
    /// Positions of the diagonal entries among the values.
    pub(super) diag: Vec<usize>,
    /// The matrix in the factor's order, where the factorization is supernodal and ordered.
    permuted: Option<Permuted>,
    l_values: Vec<f64>,
    mem: MemBuffer,
}

/// The lower triangle of the symmetric permutation P A P^T that the supernodal factorization
/// reads, laid out once per pattern: its values are gathered from the objective's pattern each
/// iteration instead of permuted afresh (faer's `permute_self_adjoint_to_unsorted`, 4 % of a
/// run). The layout is faer's own (computed by that function on the entries' indices), so the
/// factor is the same bytes.
struct Permuted {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// `values[src[k]]` is the k-th value of the permuted matrix.
    src: Vec<usize>,
    /// Positions of the diagonal entries among the permuted values.
    diag: Vec<usize>,
    values: Vec<f64>,
}

impl Permuted {
    /// The layout of P A P^T (lower triangle) for the pattern `sym` and the factor's ordering.
    fn new(
        sym: SymbolicSparseColMatRef<'_, usize>,
        chol: &SymbolicCholesky<usize>,
    ) -> Option<Self> {
        let SymbolicCholeskyRaw::Supernodal(_) = chol.raw() else {
            return None;
        };
        let perm = chol.perm()?;
        let n = sym.nrows();
        let nnz = sym.row_idx().len();
        // Index k stored as the value k: exact in f64 far beyond any pattern's size.
        let index: Vec<f64> = (0..nnz).map(|k| k as f64).collect();
        let a = SparseColMatRef::new(sym, &index);
        let mut values = vec![0.0; nnz];
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = vec![0usize; nnz];
        let mut mem = MemBuffer::new(faer::sparse::utils::permute_self_adjoint_scratch::<usize>(
            n,
        ));
        faer::sparse::utils::permute_self_adjoint_to_unsorted(
            &mut values,
            &mut col_ptr,
            &mut row_idx,
            a,
            perm,
            Side::Lower,
            Side::Lower,
            MemStack::new(&mut mem),
        );
        let src: Vec<usize> = values.iter().map(|&v| v as usize).collect();
        let diag = (0..n)
            .flat_map(|j| {
                (col_ptr[j]..col_ptr[j + 1])
                    .filter(|&k| row_idx[k] == j)
                    .collect::<Vec<_>>()
            })
            .collect();
        Some(Permuted {
            col_ptr,
            row_idx,
            src,
            diag,
            values,
        })
    }
}

impl Symbolic {
    /// The symbolic factorization of `pat`, ordered by AMD, or by `order` (`order[k]`: the
    /// unknown eliminated k-th).
    pub(super) fn new(pat: &HessianPattern, order: Option<&[usize]>) -> Self {
        let sym =
            SymbolicSparseColMatRef::new_checked(pat.n, pat.n, &pat.col_ptr, None, &pat.row_idx);
        let inverse = order.map(inverse_permutation).unwrap_or_default();
        let ordering = match order {
            None => SymmetricOrdering::Amd,
            Some(o) => {
                SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(o, &inverse, pat.n))
            }
        };
        let chol = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            ordering,
            CholeskySymbolicParams::default(),
        )
        .expect("symbolic Cholesky factorization (out of memory?)");
        let req = StackReq::any_of(&[
            chol.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            chol.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let l_values = vec![0.0; chol.len_val()];
        let permuted = Permuted::new(sym, &chol);
        Symbolic {
            col_ptr: pat.col_ptr.clone(),
            row_idx: pat.row_idx.clone(),
            chol,
            diag: pat.diagonal_slots(),
            permuted,
            l_values,
            mem: MemBuffer::new(req),
        }
    }

    /// Numerical LL^T of the matrix with lower-triangle `values` plus `tau` on the diagonal;
    /// false if not positive definite.
    pub(super) fn factorize(&mut self, values: &[f64], tau: f64) -> bool {
        let n = self.col_ptr.len() - 1;
        let stack = MemStack::new(&mut self.mem);
        if let (Some(p), SymbolicCholeskyRaw::Supernodal(supernodal)) =
            (self.permuted.as_mut(), self.chol.raw())
        {
            for (v, &k) in p.values.iter_mut().zip(&p.src) {
                *v = values[k];
            }
            if tau != 0.0 {
                for &k in &p.diag {
                    p.values[k] += tau;
                }
            }
            let sym =
                SymbolicSparseColMatRef::new_unsorted_checked(n, n, &p.col_ptr, None, &p.row_idx);
            return factorize_supernodal_numeric_llt(
                &mut self.l_values,
                SparseColMatRef::new(sym, &p.values),
                LltRegularization::default(),
                supernodal,
                Par::Seq,
                stack,
                Default::default(),
            )
            .is_ok();
        }
        let shifted;
        let values = if tau == 0.0 {
            values
        } else {
            let mut v = values.to_vec();
            for &k in &self.diag {
                v[k] += tau;
            }
            shifted = v;
            &shifted
        };
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let a = SparseColMatRef::new(sym, values);
        self.chol
            .factorize_numeric_llt(
                &mut self.l_values,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .is_ok()
    }

    /// Solve with the last successful factorization, in place.
    pub(super) fn solve(&mut self, rhs: &mut [f64]) {
        let n = rhs.len();
        let llt = LltRef::new(&self.chol, &self.l_values);
        let stack = MemStack::new(&mut self.mem);
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            stack,
        );
    }
}

/// The inverse of the permutation `order` (`inv[order[k]] = k`).
pub(super) fn inverse_permutation(order: &[usize]) -> Vec<usize> {
    let mut inv = vec![0; order.len()];
    for (k, &i) in order.iter().enumerate() {
        inv[i] = k;
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A positive definite matrix with a network's kind of pattern: two unknowns per node
    /// of an m x m grid, each coupled to both of its node's and of its 8 neighbours'
    /// (lower triangle, rows sorted), with uneven values, so that no two entries are alike
    /// and a misplaced one shows; diagonally dominant.
    fn grid_matrix(m: usize) -> (HessianPattern, Vec<f64>) {
        let n = 2 * m * m;
        let (mut col_ptr, mut row_idx, mut values) = (vec![0], Vec::new(), Vec::new());
        for j in 0..n {
            let (node, x, y) = (j / 2, (j / 2) % m, (j / 2) / m);
            let mut rows: Vec<usize> = Vec::new();
            for dy in 0..=1usize {
                for dx in -1i64..=1 {
                    let (nx, ny) = (x as i64 + dx, y + dy);
                    let other = ny * m + nx as usize;
                    if nx < 0 || nx >= m as i64 || ny >= m || other < node {
                        continue;
                    }
                    rows.extend([2 * other, 2 * other + 1].into_iter().filter(|&i| i >= j));
                }
            }
            rows.sort_unstable();
            for i in rows {
                row_idx.push(i);
                values.push(if i == j {
                    40.0 + (j as f64 * 0.37).sin()
                } else {
                    -1.0 + 0.3 * ((i * 7 + j) as f64 * 0.11).cos()
                });
            }
            col_ptr.push(row_idx.len());
        }
        let pat = HessianPattern {
            n,
            col_ptr,
            row_idx,
        };
        (pat, values)
    }

    /// faer's own route: permute the matrix, then factorize (what `Symbolic::factorize` did
    /// before it gathered into a layout kept per pattern).
    fn faer_factor(sym: &Symbolic, pat: &HessianPattern, values: &[f64]) -> Vec<f64> {
        let a =
            SymbolicSparseColMatRef::new_checked(pat.n, pat.n, &pat.col_ptr, None, &pat.row_idx);
        let mut l = vec![0.0; sym.chol.len_val()];
        let mut mem = MemBuffer::new(
            sym.chol
                .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        sym.chol
            .factorize_numeric_llt(
                &mut l,
                SparseColMatRef::new(a, values),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .expect("positive definite");
        l
    }

    #[test]
    fn the_gathered_factorization_is_faers_own_bit_for_bit_shifted_or_not() {
        let (pat, values) = grid_matrix(80);
        let mut sym = Symbolic::new(&pat, None);
        assert!(
            sym.permuted.is_some(),
            "the supernodal, ordered case is the one tested"
        );
        for tau in [0.0, 0.75] {
            let mut shifted = values.clone();
            for &k in &pat.diagonal_slots() {
                shifted[k] += tau;
            }
            let reference = faer_factor(&sym, &pat, &shifted);
            assert!(sym.factorize(&values, tau));
            let same = sym
                .l_values
                .iter()
                .zip(&reference)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "tau = {tau}: the factor differs from faer's");
        }
        // An indefinite matrix is refused on either route.
        let mut negative = values.clone();
        negative[pat.diagonal_slots()[pat.n / 2]] = -3.0;
        assert!(!sym.factorize(&negative, 0.0));
    }
}

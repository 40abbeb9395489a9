//! The numeric phase (up-looking LDLᵀ) and the triangular solves.

use super::symbolic::LdltSymbolic;
use super::{CsMat, SparseError};
use std::sync::Arc;

/// Relative pivot tolerance: pivot `k` counts as zero (or, for
/// [`PivotCheck::PositiveDefinite`], as non-positive) when
/// `|d_k| <= PIVOT_TOLERANCE · |a_kk|`, or `<= PIVOT_TOLERANCE · max|a_ij|`
/// when the diagonal entry `a_kk` is zero. For an SPD matrix `0 < d_k <= a_kk`,
/// so a pivot many orders of magnitude below its diagonal entry means the
/// leading block is singular to working precision (for instance the constant
/// null vector of an unshifted Laplacian shows up as `d_n / a_nn ≈ 1e-16`).
/// This is a heuristic: a nearly singular matrix can pass, so callers that
/// care should check the residual.
pub const PIVOT_TOLERANCE: f64 = 1e-14;

/// What a pivot must satisfy for the factorization to succeed. No pivoting
/// is done (the AMD order is fixed by the pattern alone), so the check is
/// what stands between an unsuitable matrix and garbage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PivotCheck {
    /// Every pivot `d_k > tolerance` (the matrix is symmetric positive
    /// definite); otherwise [`SparseError::NotPositiveDefinite`].
    PositiveDefinite,
    /// Every pivot `|d_k| > tolerance`; otherwise [`SparseError::ZeroPivot`].
    /// For symmetric quasi-definite matrices `[[A, Bᵀ], [B, −C]]` (A, C
    /// positive definite), which have an LDLᵀ for *every* symmetric ordering
    /// (Vanderbei 1995), e.g. regularized KKT systems.
    NonZero,
}

/// Numbers of positive and negative pivots, which by Sylvester's law of
/// inertia are the numbers of positive and negative eigenvalues of `A`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Inertia {
    pub positive: usize,
    pub negative: usize,
}

/// A sparse factorization `PAPᵀ = L D Lᵀ` of a symmetric matrix `A`, with
/// `P` the AMD permutation, `L` unit lower triangular, `D` diagonal.
///
/// See the [module docs](super) for a worked example, invariants and costs.
#[derive(Clone, Debug)]
pub struct Ldlt {
    symbolic: Arc<LdltSymbolic>,
    check: PivotCheck,
    /// Strictly lower `L`, values in the symbolic column structure.
    lx: Vec<f64>,
    /// Pivots `D`, in permuted order.
    d: Vec<f64>,
    /// Dense accumulator for one row of `L`; all zero between rows.
    y: Vec<f64>,
    /// Per column of `L`, the next free slot while rows are appended.
    next: Vec<usize>,
}

impl Ldlt {
    /// Analyzes and factors the symmetric matrix `a` (full symmetric
    /// storage, CSC or CSR; see [`LdltSymbolic::analyze`]).
    ///
    /// # Errors
    /// [`SparseError::NotSquare`], [`SparseError::TooLarge`],
    /// [`SparseError::NonFinite`], and the pivot failure of `check`
    /// ([`SparseError::NotPositiveDefinite`] or [`SparseError::ZeroPivot`]).
    pub fn factor(a: &CsMat<f64>, check: PivotCheck) -> Result<Ldlt, SparseError> {
        Ldlt::from_symbolic(LdltSymbolic::analyze(a)?, a, check)
    }

    /// Factors `a` with an existing analysis of its pattern (pass an
    /// `Arc<LdltSymbolic>` to share one analysis between factorizations).
    /// Allocates `L`'s storage once, `O(nnz(L) + n)`.
    ///
    /// # Errors
    /// [`SparseError::PatternMismatch`] if `a`'s pattern is not the analyzed
    /// one, otherwise as [`Ldlt::refactor`].
    pub fn from_symbolic(
        symbolic: impl Into<Arc<LdltSymbolic>>,
        a: &CsMat<f64>,
        check: PivotCheck,
    ) -> Result<Ldlt, SparseError> {
        let symbolic = symbolic.into();
        let n = symbolic.dim();
        let mut ldlt = Ldlt {
            lx: vec![0.0; symbolic.nnz_l()],
            d: vec![0.0; n],
            y: vec![0.0; n],
            next: vec![0; n],
            symbolic,
            check,
        };
        ldlt.refactor(a)?;
        Ok(ldlt)
    }

    /// Factors a new matrix with the analyzed pattern, reusing the ordering,
    /// the elimination tree and all storage (no allocation). This is the
    /// per-iteration call of a Newton loop.
    ///
    /// Cost: `O(nnz(A))` to check the pattern and values, plus
    /// `Σ_j |L_{*j}|²` multiply–adds (`|L_{*j}|` = entries in column `j`).
    ///
    /// # Errors
    /// - [`SparseError::PatternMismatch`] if `a`'s shape, pointers or indices
    ///   differ from the analyzed ones.
    /// - [`SparseError::NonFinite`] for a NaN or infinite stored entry.
    /// - [`SparseError::NotPositiveDefinite`] / [`SparseError::ZeroPivot`]
    ///   per the [`PivotCheck`], naming the original row of the failing pivot.
    ///
    /// After an error the factorization holds no valid values: its pivots
    /// are set to NaN, so solves return NaN until a `refactor` succeeds.
    pub fn refactor(&mut self, a: &CsMat<f64>) -> Result<(), SparseError> {
        let result = self.refactor_inner(a);
        if result.is_err() {
            self.d.fill(f64::NAN);
        }
        result
    }

    fn refactor_inner(&mut self, a: &CsMat<f64>) -> Result<(), SparseError> {
        if !self.symbolic.matches_pattern(a) {
            return Err(SparseError::PatternMismatch);
        }
        let scale = finite_max_abs(a)?;
        let s = &*self.symbolic;
        let data = a.data();
        let (lx, d, y, next) = (&mut self.lx, &mut self.d, &mut self.y, &mut self.next);
        next.copy_from_slice(&s.l_colptr[..s.n]);
        // Up-looking LDLᵀ (Davis, "Algorithm 849: A concise sparse Cholesky
        // factorization package", 2005): row k of L solves
        // L_{0..k,0..k} D y = c_{0..k,k}, a sparse triangular solve over the
        // precomputed row pattern of L; then d_k = c_kk − Σ_i L_ki y_i.
        for k in 0..s.n {
            for q in s.c_ptr[k]..s.c_ptr[k + 1] {
                y[s.c_row[q] as usize] += data[s.c_src[q]];
            }
            let akk = y[k];
            y[k] = 0.0;
            let mut dk = akk;
            // Ascending column order is a topological order of the row
            // subtree: column i only updates rows > i.
            for &i in &s.r_col[s.r_ptr[k]..s.r_ptr[k + 1]] {
                let i = i as usize;
                let yi = y[i];
                y[i] = 0.0;
                let (start, end) = (s.l_colptr[i], next[i]);
                // Rows of column i filled so far are exactly its rows < k.
                for (&r, &l) in s.l_rowind[start..end].iter().zip(&lx[start..end]) {
                    y[r as usize] -= l * yi;
                }
                let lki = yi / d[i];
                dk -= lki * yi;
                lx[end] = lki;
                next[i] = end + 1;
            }
            d[k] = dk;
            // y is all zero again: every row touched above is in row k's pattern.
            let tiny = PIVOT_TOLERANCE * if akk != 0.0 { akk.abs() } else { scale };
            let pivot = s.perm[k] as usize;
            match self.check {
                PivotCheck::PositiveDefinite if dk <= tiny || dk.is_nan() => {
                    return Err(SparseError::NotPositiveDefinite { pivot, value: dk });
                }
                PivotCheck::NonZero if dk.abs() <= tiny || dk.is_nan() => {
                    return Err(SparseError::ZeroPivot { pivot });
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Solves `A x = b`.
    ///
    /// Cost: `O(n + nnz(L))`, one allocation of the result.
    ///
    /// # Panics
    /// If `b.len() != self.dim()` (use [`Ldlt::try_solve`] for a `Result`).
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = b.to_vec();
        self.solve_in_place(&mut x);
        x
    }

    /// Overwrites `x` (holding `b`) with the solution of `A x = b`.
    /// Allocates one length-`n` workspace for the permutation.
    ///
    /// # Panics
    /// If `x.len() != self.dim()` (use [`Ldlt::try_solve_in_place`] for a `Result`).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        if let Err(e) = self.try_solve_in_place(x) {
            panic!("Ldlt::solve_in_place: {e}");
        }
    }

    /// Like [`Ldlt::solve`], with the length checked.
    ///
    /// # Errors
    /// [`SparseError::DimensionMismatch`] if `b.len() != self.dim()`.
    pub fn try_solve(&self, b: &[f64]) -> Result<Vec<f64>, SparseError> {
        let mut x = b.to_vec();
        self.try_solve_in_place(&mut x)?;
        Ok(x)
    }

    /// Like [`Ldlt::solve_in_place`], with the length checked.
    ///
    /// # Errors
    /// [`SparseError::DimensionMismatch`] if `x.len() != self.dim()`.
    pub fn try_solve_in_place(&self, x: &mut [f64]) -> Result<(), SparseError> {
        let s = &*self.symbolic;
        if x.len() != s.n {
            return Err(SparseError::DimensionMismatch { expected: s.n, got: x.len() });
        }
        // x = P⁻¹ L⁻ᵀ D⁻¹ L⁻¹ P b, with w = P b in permuted numbering.
        let mut w: Vec<f64> = s.perm.iter().map(|&p| x[p as usize]).collect();
        for j in 0..s.n {
            let wj = w[j];
            if wj != 0.0 {
                let range = s.l_colptr[j]..s.l_colptr[j + 1];
                for (&r, &l) in s.l_rowind[range.clone()].iter().zip(&self.lx[range]) {
                    w[r as usize] -= l * wj;
                }
            }
        }
        for (wj, &dj) in w.iter_mut().zip(&self.d) {
            *wj /= dj;
        }
        for j in (0..s.n).rev() {
            let range = s.l_colptr[j]..s.l_colptr[j + 1];
            let mut t = w[j];
            for (&r, &l) in s.l_rowind[range.clone()].iter().zip(&self.lx[range]) {
                t -= l * w[r as usize];
            }
            w[j] = t;
        }
        for (&p, &wk) in s.perm.iter().zip(&w) {
            x[p as usize] = wk;
        }
        Ok(())
    }

    /// The dimension `n`.
    pub fn dim(&self) -> usize {
        self.symbolic.dim()
    }

    /// Entries of `L` strictly below the diagonal.
    pub fn nnz_l(&self) -> usize {
        self.symbolic.nnz_l()
    }

    /// The pivots `D`, in elimination order: `d()[k]` belongs to original
    /// row `self.symbolic().permutation()[k]`.
    pub fn d(&self) -> &[f64] {
        &self.d
    }

    /// Numbers of positive and negative pivots (= eigenvalues of `A`, by
    /// Sylvester's law of inertia). A successful factorization has no zero pivot.
    pub fn inertia(&self) -> Inertia {
        let positive = self.d.iter().filter(|&&v| v > 0.0).count();
        let negative = self.d.iter().filter(|&&v| v < 0.0).count();
        Inertia { positive, negative }
    }

    /// The analysis this factorization uses (clone the `Arc` to reuse it).
    pub fn symbolic(&self) -> &Arc<LdltSymbolic> {
        &self.symbolic
    }

    /// The pivot check `refactor` applies.
    pub fn pivot_check(&self) -> PivotCheck {
        self.check
    }
}

/// Largest `|a_ij|` over the stored entries.
///
/// # Errors
/// [`SparseError::NonFinite`] naming the first NaN/infinite entry.
fn finite_max_abs(a: &CsMat<f64>) -> Result<f64, SparseError> {
    let mut max = 0.0f64;
    let mut all_finite = true;
    for &v in a.data() {
        all_finite &= v.is_finite();
        max = max.max(v.abs());
    }
    if all_finite {
        return Ok(max);
    }
    for (outer, vec) in a.outer_iterator().enumerate() {
        for (inner, &v) in vec.iter() {
            if !v.is_finite() {
                let (row, col) = if a.is_csc() { (inner, outer) } else { (outer, inner) };
                return Err(SparseError::NonFinite { row, col });
            }
        }
    }
    unreachable!("a non-finite value is stored in some outer vector")
}

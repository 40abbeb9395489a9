//! The numeric phase (up-looking LDLᵀ) and the triangular solves.

use super::symbolic::{LdltSymbolic, RowPatterns};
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
    /// Row indices of strictly lower `L` by column (ascending), written by
    /// the first complete numeric pass: they are the transpose of the
    /// row patterns the numeric pass walks, cheapest to produce while filling `lx`.
    l_rowind: Vec<u32>,
    /// Whether `l_rowind` is complete (a numeric pass has finished).
    rows_ready: bool,
    /// Values of strictly lower `L`, by column.
    lx: Vec<f64>,
    /// Pivots `D`, in permuted order.
    d: Vec<f64>,
    /// Dense accumulator for one row of `L`; all zero between rows.
    y: Vec<f64>,
    /// Per column of `L`, the next free slot while rows are appended.
    next: Vec<usize>,
    /// Scratch for the row patterns of `L`, walked again in every pass.
    rows: RowPatterns,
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
            l_rowind: vec![0; symbolic.nnz_l()],
            rows_ready: false,
            lx: vec![0.0; symbolic.nnz_l()],
            d: vec![0.0; n],
            y: vec![0.0; n],
            next: vec![0; n],
            rows: RowPatterns::new(n),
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
        if self.rows_ready {
            self.numeric::<false>(a.data(), scale)
        } else {
            self.numeric::<true>(a.data(), scale)?;
            self.rows_ready = true;
            Ok(())
        }
    }

    /// The numeric pass over values `data` (in the analyzed layout), also
    /// writing `L`'s row indices when `WRITE_ROWS`.
    fn numeric<const WRITE_ROWS: bool>(&mut self, data: &[f64], scale: f64) -> Result<(), SparseError> {
        let s = &*self.symbolic;
        let (l_rowind, lx, d, y, next, rows) =
            (&mut self.l_rowind, &mut self.lx, &mut self.d, &mut self.y, &mut self.next, &mut self.rows);
        next.copy_from_slice(&s.l_colptr[..s.n]);
        rows.reset();
        // Up-looking LDLᵀ (Davis, "Algorithm 849: A concise sparse Cholesky
        // factorization package", 2005): row k of L solves
        // L_{0..k,0..k} D y = c_{0..k,k}, a sparse triangular solve over the
        // row pattern of L; then d_k = c_kk − Σ_i L_ki y_i.
        for k in 0..s.n {
            for q in s.c_ptr[k]..s.c_ptr[k + 1] {
                y[s.c_row[q] as usize] += data[s.c_src[q]];
            }
            let akk = y[k];
            y[k] = 0.0;
            let mut dk = akk;
            // The row pattern is in topological order: column i updates
            // only rows that are its etree ancestors, which come later.
            let upper = &s.c_row[s.c_ptr[k]..s.c_ptr[k + 1]];
            // The diagonal entry (row k) starts no path: it is k itself, marked.
            for &i in rows.of_row(k, upper, |i| s.parent[i]) {
                let i = i as usize;
                let yi = y[i];
                y[i] = 0.0;
                let (start, end) = (s.l_colptr[i], next[i]);
                // Rows of column i filled so far are exactly its rows < k.
                // SAFETY: rows of L are < n = y.len() (symbolic invariant).
                unsafe { scatter_sub(y, &l_rowind[start..end], &lx[start..end], yi) };
                let lki = yi / d[i];
                dk -= lki * yi;
                lx[end] = lki;
                if WRITE_ROWS {
                    l_rowind[end] = k as u32;
                }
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
                // SAFETY: rows of L are < n = w.len() (symbolic invariant).
                unsafe { scatter_sub(&mut w, &self.l_rowind[range.clone()], &self.lx[range], wj) };
            }
        }
        for (wj, &dj) in w.iter_mut().zip(&self.d) {
            *wj /= dj;
        }
        for j in (0..s.n).rev() {
            let range = s.l_colptr[j]..s.l_colptr[j + 1];
            // SAFETY: rows of L are < n = w.len() (symbolic invariant).
            w[j] -= unsafe { gather_dot(&w, &self.l_rowind[range.clone()], &self.lx[range]) };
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

    /// The structure of strictly lower `L` (permuted numbering): column
    /// pointers and row indices, ascending within each column; `L`'s values
    /// in the same layout are [`Ldlt::l_values`].
    pub fn l_structure(&self) -> (&[usize], &[u32]) {
        (&self.symbolic.l_colptr, &self.l_rowind)
    }

    /// Values of strictly lower `L`, in the layout of [`Ldlt::l_structure`].
    pub fn l_values(&self) -> &[f64] {
        &self.lx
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

/// `y[rows[t]] -= vals[t] · alpha` for all `t`: the kernel of both the
/// factorization and the forward solve, without per-element bounds checks
/// (they cost ~20% of the factorization).
///
/// # Safety
/// Every `rows[t] < y.len()`. Callers pass row indices of `L`, which
/// `LdltSymbolic::analyze` builds from `0..n`, and a length-`n` `y`.
#[inline(always)]
unsafe fn scatter_sub(y: &mut [f64], rows: &[u32], vals: &[f64], alpha: f64) {
    debug_assert!(rows.iter().all(|&r| (r as usize) < y.len()));
    for (&r, &l) in rows.iter().zip(vals) {
        // SAFETY: r < y.len() by the function's contract.
        unsafe { *y.get_unchecked_mut(r as usize) -= l * alpha };
    }
}

/// `Σ_t vals[t] · w[rows[t]]`: the kernel of the backward solve.
///
/// # Safety
/// Every `rows[t] < w.len()`, as for [`scatter_sub`].
#[inline(always)]
unsafe fn gather_dot(w: &[f64], rows: &[u32], vals: &[f64]) -> f64 {
    debug_assert!(rows.iter().all(|&r| (r as usize) < w.len()));
    let mut t = 0.0;
    for (&r, &l) in rows.iter().zip(vals) {
        // SAFETY: r < w.len() by the function's contract.
        t += l * unsafe { *w.get_unchecked(r as usize) };
    }
    t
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

//! The numeric phase (left-looking supernodal LDLᵀ) and the triangular solves.

use super::dense::{dot, sub_ldlt_product, sub_mat_vec};
use super::symbolic::{LdltSymbolic, NONE};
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

/// Columns of a supernode's diagonal block factored together before the
/// rest of the block is updated with them (the panel's trailing update is a
/// [`sub_ldlt_product`] with `PANEL` terms).
const PANEL: usize = 32;

/// A sparse factorization `PAPᵀ = L D Lᵀ` of a symmetric matrix `A`, with
/// `P` the fill-reducing permutation, `L` unit lower triangular, `D` diagonal.
///
/// `L` is stored by supernodes (see [`LdltSymbolic`]): each one a dense
/// column-major block. See the [module docs](super) for a worked example,
/// invariants and costs.
#[derive(Clone, Debug)]
pub struct Ldlt {
    symbolic: Arc<LdltSymbolic>,
    check: PivotCheck,
    /// The supernodes' blocks of `L`, strictly lower part (a block's
    /// diagonal holds a copy of its pivots; its upper triangle is scratch).
    lx: Vec<f64>,
    /// Pivots `D`, in permuted order.
    d: Vec<f64>,
    /// Per row of `L`, its position in the rows of the supernode being
    /// factored (valid for that supernode's rows only).
    relmap: Vec<u32>,
    /// One descendant's update before it is scattered (`max_block` entries).
    update: Vec<f64>,
    /// Positions in the current supernode of a descendant's rows.
    map: Vec<u32>,
    /// Per supernode, the first of the supernodes whose next rows to update
    /// lie in it (linked through `next`); each factored supernode is in
    /// exactly one such list until its last rows are used.
    head: Vec<u32>,
    next: Vec<u32>,
    /// Per factored supernode, the position in its rows of the first row not
    /// yet used to update a later supernode.
    pos: Vec<u32>,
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
    /// Allocates `L`'s storage once ([`LdltSymbolic::stored_entries`]
    /// values) and `O(n)` workspace plus one block of the largest supernode.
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
        let (n, ns) = (symbolic.dim(), symbolic.supernode_count());
        let mut ldlt = Ldlt {
            lx: vec![0.0; symbolic.stored_entries()],
            d: vec![0.0; n],
            relmap: vec![0; n],
            update: vec![0.0; symbolic.max_block],
            map: vec![0; symbolic.max_rows],
            head: vec![NONE; ns],
            next: vec![NONE; ns],
            pos: vec![0; ns],
            symbolic,
            check,
        };
        ldlt.refactor(a)?;
        Ok(ldlt)
    }

    /// Factors a new matrix with the analyzed pattern, reusing the ordering,
    /// the supernodes and all storage (no allocation). This is the
    /// per-iteration call of a Newton loop.
    ///
    /// Cost: `O(nnz(A))` to check the pattern and values, plus
    /// `Σ_j |L_{*j}|²` multiply–adds (`|L_{*j}|` = entries in column `j`,
    /// amalgamation zeros included), nearly all in dense kernels.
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
        self.numeric(a.data(), scale)
    }

    /// The numeric pass over values `data` (in the analyzed layout).
    ///
    /// Left-looking supernodal LDLᵀ (Ng & Peyton 1993, "Block sparse Cholesky
    /// algorithms on advanced uniprocessor computers"; CHOLMOD's
    /// `super_numeric` is the same scheme): supernodes in order; each gathers
    /// its columns of `PAPᵀ`, subtracts the update `L_d D_d L_dᵀ` of every
    /// descendant `d` whose rows reach its columns (one dense product per
    /// descendant, scattered once), then factors its block densely. The
    /// descendants of a supernode are found without a search: each factored
    /// supernode waits in the list of the supernode its next unused row
    /// falls in. Workspace is one update block; nothing is stacked, so the
    /// peak memory is `L` itself.
    fn numeric(&mut self, data: &[f64], scale: f64) -> Result<(), SparseError> {
        let s = &*self.symbolic;
        let Ldlt { lx, d, relmap, update, map, head, next, pos, check, .. } = self;
        head.fill(NONE);
        for sn in 0..s.supernode_count() {
            let (f, k, rows, range) = s.supernode(sn);
            let m = rows.len();
            let (done, rest) = lx.split_at_mut(range.start);
            let block = &mut rest[..m * k];
            let (d_done, d_here) = d.split_at_mut(f);
            let d_here = &mut d_here[..k];
            for (i, &r) in rows.iter().enumerate() {
                relmap[r as usize] = i as u32;
            }

            // Column j of PAPᵀ, rows >= j, all among the supernode's rows;
            // the diagonal entry a_jj is kept in d_j until its pivot replaces it.
            block.fill(0.0);
            d_here.fill(0.0);
            for jj in 0..k {
                let j = f + jj;
                let col = &mut block[jj * m..(jj + 1) * m];
                for q in s.c_ptr[j]..s.c_ptr[j + 1] {
                    let r = s.c_row[q] as usize;
                    let v = data[s.c_src[q]];
                    col[relmap[r] as usize] += v;
                    if r == j {
                        d_here[jj] += v;
                    }
                }
            }

            // Updates from the descendants whose next rows lie in this supernode.
            let mut desc = std::mem::replace(&mut head[sn], NONE);
            while desc != NONE {
                let dn = desc as usize;
                desc = next[dn];
                let (fd, kd, drows, drange) = s.supernode(dn);
                let md = drows.len();
                let p1 = pos[dn] as usize;
                // Rows are ascending: those in this supernode's columns come first.
                let p2 = p1 + drows[p1..].iter().take_while(|&&r| (r as usize) < f + k).count();
                let (ncols, nrows) = (p2 - p1, md - p1);
                let dblock = &done[drange][p1..];
                let dd = &d_done[fd..fd + kd];
                let first = relmap[drows[p1] as usize] as usize;
                if relmap[drows[md - 1] as usize] as usize == first + nrows - 1 {
                    // The rows are consecutive in this supernode too (they
                    // are its rows from `first` on): update in place.
                    sub_ldlt_product(&mut block[first * m + first..], m, dblock, md, dd, nrows, ncols);
                } else {
                    let u = &mut update[..nrows * ncols];
                    u.fill(0.0);
                    sub_ldlt_product(u, nrows, dblock, md, dd, nrows, ncols);
                    let map = &mut map[..nrows];
                    for (slot, &r) in map.iter_mut().zip(&drows[p1..]) {
                        *slot = relmap[r as usize];
                    }
                    for (j, ucol) in u.chunks_exact(nrows).enumerate() {
                        let col = &mut block[map[j] as usize * m..][..m];
                        // SAFETY: map holds positions among this supernode's
                        // m rows: a descendant's rows from its columns on are
                        // among them (symbolic invariant).
                        unsafe { scatter_add(col, &map[j..], &ucol[j..]) };
                    }
                }
                pos[dn] = p2 as u32;
                if p2 < md {
                    let t = s.col_super[drows[p2] as usize] as usize;
                    next[dn] = head[t];
                    head[t] = dn as u32;
                }
            }

            factor_block(block, m, k, d_here, *check, scale).map_err(|(jj, value)| {
                let pivot = s.perm[f + jj] as usize;
                match check {
                    PivotCheck::PositiveDefinite => SparseError::NotPositiveDefinite { pivot, value },
                    PivotCheck::NonZero => SparseError::ZeroPivot { pivot },
                }
            })?;
            pos[sn] = k as u32;
            if m > k {
                let t = s.col_super[rows[k] as usize] as usize;
                next[sn] = head[t];
                head[t] = sn as u32;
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
    /// Allocates one workspace of length `n` plus the rows of the largest
    /// supernode.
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
        // x = P⁻¹ L⁻ᵀ D⁻¹ L⁻¹ P b, with w = P b in permuted numbering. Per
        // supernode: a dense triangular solve with its diagonal block, and
        // one dense product with the rows below, through a contiguous copy
        // `t` of the entries of w those rows touch. A supernode of at most
        // `NARROW` columns goes column by column through the row indices
        // instead: the copy would cost more passes than it saves (on the
        // 10⁴-unknown problems of `bench_ldlt` this is ~20% of the solve).
        const NARROW: usize = 2;
        let mut w: Vec<f64> = s.perm.iter().map(|&p| x[p as usize]).collect();
        let mut t = vec![0.0; s.max_rows];
        let ns = s.supernode_count();
        for sn in 0..ns {
            let (f, k, rows, range) = s.supernode(sn);
            let (m, block) = (rows.len(), &self.lx[range]);
            if k <= NARROW {
                for jj in 0..k {
                    let wj = w[f + jj];
                    for (&r, &l) in rows[jj + 1..].iter().zip(&block[jj * m + jj + 1..(jj + 1) * m]) {
                        w[r as usize] -= l * wj;
                    }
                }
                continue;
            }
            let wf = &mut w[f..f + k];
            for jj in 0..k {
                let wj = wf[jj];
                let col = &block[jj * m..jj * m + k];
                for (wi, &l) in wf[jj + 1..].iter_mut().zip(&col[jj + 1..]) {
                    *wi -= l * wj;
                }
            }
            if m > k {
                let t = &mut t[..m - k];
                t.fill(0.0);
                sub_mat_vec(t, &block[k..], m, wf);
                for (&r, &v) in rows[k..].iter().zip(t.iter()) {
                    w[r as usize] += v;
                }
            }
        }
        for (wj, &dj) in w.iter_mut().zip(&self.d) {
            *wj /= dj;
        }
        for sn in (0..ns).rev() {
            let (f, k, rows, range) = s.supernode(sn);
            let (m, block) = (rows.len(), &self.lx[range]);
            if k <= NARROW {
                for jj in (0..k).rev() {
                    let mut sum = 0.0;
                    for (&r, &l) in rows[jj + 1..].iter().zip(&block[jj * m + jj + 1..(jj + 1) * m]) {
                        sum += l * w[r as usize];
                    }
                    w[f + jj] -= sum;
                }
                continue;
            }
            let t = &mut t[..m - k];
            for (ti, &r) in t.iter_mut().zip(&rows[k..]) {
                *ti = w[r as usize];
            }
            let wf = &mut w[f..f + k];
            for jj in (0..k).rev() {
                let col = &block[jj * m..(jj + 1) * m];
                wf[jj] -= dot(&col[k..], t) + dot(&col[jj + 1..k], &wf[jj + 1..]);
            }
        }
        for (&p, &wk) in s.perm.iter().zip(&w) {
            x[p as usize] = wk;
        }
        Ok(())
    }

    /// Solves `A X = B` for `count` right-hand sides at once, in place:
    /// `b` holds them column-major (`n × count`, each one contiguous).
    /// Equivalent to `count` calls of [`Ldlt::try_solve_in_place`], but `L`
    /// is read once for all of them (a solve is bound by reading `L`, so
    /// this is several times faster than one at a time for 8–16 columns);
    /// the rounding of the parameterization needs `K⁻¹ e_j` for every
    /// integer variable `j` of one factorization.
    ///
    /// # Errors
    /// [`SparseError::DimensionMismatch`] if `b.len() != self.dim() · count`.
    pub fn try_solve_many_in_place(&self, b: &mut [f64], count: usize) -> Result<(), SparseError> {
        let s = &*self.symbolic;
        let (n, r) = (s.n, count);
        if b.len() != n * r {
            return Err(SparseError::DimensionMismatch { expected: n * r, got: b.len() });
        }
        if r == 0 {
            return Ok(());
        }
        // w[i·r + c] = (P b_c)[i]: the right-hand sides interleaved, so that
        // every entry of L updates r contiguous numbers.
        let mut w = vec![0.0; n * r];
        for (i, &p) in s.perm.iter().enumerate() {
            for c in 0..r {
                w[i * r + c] = b[c * n + p as usize];
            }
        }
        let ns = s.supernode_count();
        // Forward, L W' = W: column j (row list `rows`, its own row first)
        // updates the rows below it, which all come after j.
        for sn in 0..ns {
            let (f, k, rows, range) = s.supernode(sn);
            let (m, block) = (rows.len(), &self.lx[range]);
            for jj in 0..k {
                let j = f + jj;
                let (head, tail) = w.split_at_mut((j + 1) * r);
                let wj = &head[j * r..];
                for (&row, &l) in rows[jj + 1..].iter().zip(&block[jj * m + jj + 1..(jj + 1) * m]) {
                    let target = &mut tail[(row as usize - j - 1) * r..][..r];
                    for (t, &v) in target.iter_mut().zip(wj) {
                        *t -= l * v;
                    }
                }
            }
        }
        for (i, &d) in self.d.iter().enumerate() {
            for v in &mut w[i * r..(i + 1) * r] {
                *v /= d;
            }
        }
        // Backward, Lᵀ X = W'': column j gathers from the rows below it.
        for sn in (0..ns).rev() {
            let (f, k, rows, range) = s.supernode(sn);
            let (m, block) = (rows.len(), &self.lx[range]);
            for jj in (0..k).rev() {
                let j = f + jj;
                let (head, tail) = w.split_at_mut((j + 1) * r);
                let wj = &mut head[j * r..];
                for (&row, &l) in rows[jj + 1..].iter().zip(&block[jj * m + jj + 1..(jj + 1) * m]) {
                    let source = &tail[(row as usize - j - 1) * r..][..r];
                    for (t, &v) in wj.iter_mut().zip(source) {
                        *t -= l * v;
                    }
                }
            }
        }
        for (i, &p) in s.perm.iter().enumerate() {
            for c in 0..r {
                b[c * n + p as usize] = w[i * r + c];
            }
        }
        Ok(())
    }

    /// The dimension `n`.
    pub fn dim(&self) -> usize {
        self.symbolic.dim()
    }

    /// Entries of `L` strictly below the diagonal, not counting the explicit
    /// zeros of relaxed amalgamation (see [`LdltSymbolic::nnz_l`]).
    pub fn nnz_l(&self) -> usize {
        self.symbolic.nnz_l()
    }

    /// Strictly lower `L` expanded to compressed columns (permuted
    /// numbering): column pointers, row indices ascending within each
    /// column, values. It is the stored pattern, so it holds every
    /// structural nonzero and, in amalgamated supernodes, some explicit
    /// zeros (exactly `0.0`: no update ever reaches them). Allocates
    /// `O(stored entries)`; for inspection and tests, not for solving.
    pub fn l_columns(&self) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
        let s = &*self.symbolic;
        let mut colptr = vec![0usize];
        let (mut rowind, mut values) = (Vec::new(), Vec::new());
        for sn in 0..s.supernode_count() {
            let (_, k, rows, range) = s.supernode(sn);
            let (m, block) = (rows.len(), &self.lx[range]);
            for jj in 0..k {
                rowind.extend_from_slice(&rows[jj + 1..]);
                values.extend_from_slice(&block[jj * m + jj + 1..(jj + 1) * m]);
                colptr.push(rowind.len());
            }
        }
        (colptr, rowind, values)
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

/// Dense LDLᵀ of a supernode's `m × k` block (column-major, leading
/// dimension `m`, every descendant's update already subtracted): the
/// diagonal block becomes `L₁₁` and `D`, the rows below become
/// `L₂₁ = A₂₁ L₁₁⁻ᵀ D⁻¹`. By panels of [`PANEL`] columns: each column of a
/// panel is updated by the panel's earlier columns (left-looking), then the
/// rest of the block by the whole panel at once (one [`sub_ldlt_product`]).
///
/// `d` holds each column's diagonal entry `a_jj` of `PAPᵀ` on entry (the
/// reference of the relative pivot test, [`PIVOT_TOLERANCE`]) and the pivots
/// on return. On a failing pivot returns its column in the block and value.
fn factor_block(block: &mut [f64], m: usize, k: usize, d: &mut [f64], check: PivotCheck, scale: f64) -> Result<(), (usize, f64)> {
    let mut p0 = 0;
    while p0 < k {
        let p1 = (p0 + PANEL).min(k);
        for j in p0..p1 {
            let (left, right) = block.split_at_mut(j * m);
            let col = &mut right[j..m];
            if j > p0 {
                sub_ldlt_product(col, m, &left[p0 * m + j..], m, &d[p0..j], m - j, 1);
            }
            let dj = col[0];
            let akk = d[j];
            let tiny = PIVOT_TOLERANCE * if akk != 0.0 { akk.abs() } else { scale };
            let fails = match check {
                PivotCheck::PositiveDefinite => dj <= tiny,
                PivotCheck::NonZero => dj.abs() <= tiny,
            };
            if fails || dj.is_nan() {
                return Err((j, dj));
            }
            d[j] = dj;
            for l in &mut col[1..] {
                *l /= dj;
            }
        }
        if p1 < k {
            let (left, right) = block.split_at_mut(p1 * m);
            sub_ldlt_product(&mut right[p1..], m, &left[p0 * m + p1..], m, &d[p0..p1], m - p1, k - p1);
        }
        p0 = p1;
    }
    Ok(())
}

/// `col[rows[t]] += vals[t]` for all `t`: the scatter of a descendant's
/// update into a supernode, without per-element bounds checks.
///
/// # Safety
/// Every `rows[t] < col.len()`.
#[inline(always)]
unsafe fn scatter_add(col: &mut [f64], rows: &[u32], vals: &[f64]) {
    debug_assert!(rows.iter().all(|&r| (r as usize) < col.len()));
    for (&r, &v) in rows.iter().zip(vals) {
        // SAFETY: r < col.len() by the function's contract.
        unsafe { *col.get_unchecked_mut(r as usize) += v };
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

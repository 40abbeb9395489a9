//! The symbolic phase: fill-reducing ordering, elimination tree, the exact
//! structure of `L`, and the plan that gathers `A`'s values into `PAPᵀ`.
//!
//! Everything here depends on the sparsity pattern only, so one analysis
//! serves every matrix with that pattern (every Newton step of a flow).

use super::{CsMat, SparseError};

/// "No parent" in the elimination tree (a root).
pub(crate) const NONE: u32 = u32::MAX;

/// The reusable, pattern-only part of an LDLᵀ factorization of `PAPᵀ`.
///
/// Built by [`LdltSymbolic::analyze`]; consumed (shared) by
/// [`Ldlt::from_symbolic`](super::Ldlt::from_symbolic). Holds:
///
/// - the AMD permutation `perm` (`perm[k]` = original index of the `k`-th pivot);
/// - the elimination tree of `PAPᵀ`;
/// - the structure of the strictly lower triangle of `L`, by columns (the
///   storage the numeric phase fills, sized exactly once) and by rows (the
///   order the up-looking numeric phase visits it in);
/// - a gather plan: for each column `k` of the upper triangle of `PAPᵀ`,
///   which stored entries of `A` land in which row;
/// - a copy of `A`'s pattern, so `refactor` can reject a different one.
///
/// Memory is `O(nnz(A) + nnz(L) + n)`: 4 bytes per entry of `L` for each of
/// its two index structures, 16 bytes per stored entry of `A`.
#[derive(Clone, Debug)]
pub struct LdltSymbolic {
    pub(crate) n: usize,
    pub(crate) perm: Vec<u32>,
    pub(crate) parent: Vec<u32>,
    /// Column pointers of strict-lower `L` (length `n + 1`).
    pub(crate) l_colptr: Vec<usize>,
    /// Row indices of strict-lower `L`, ascending within each column.
    pub(crate) l_rowind: Vec<u32>,
    /// Row pointers of strict-lower `L` (length `n + 1`).
    pub(crate) r_ptr: Vec<usize>,
    /// Column indices of strict-lower `L` by row, ascending within each row.
    pub(crate) r_col: Vec<u32>,
    /// Column pointers of the upper triangle (with diagonal) of `PAPᵀ`.
    pub(crate) c_ptr: Vec<usize>,
    /// Permuted row index `r <= k` of each gathered entry.
    pub(crate) c_row: Vec<u32>,
    /// Position in `A.data()` of each gathered entry.
    pub(crate) c_src: Vec<usize>,
    /// `A`'s pattern as analyzed (outer pointers and inner indices).
    pub(crate) a_indptr: Vec<usize>,
    pub(crate) a_indices: Vec<usize>,
}

impl LdltSymbolic {
    /// Analyzes the sparsity pattern of the symmetric matrix `a`.
    ///
    /// `a` must hold **both triangles** (full symmetric storage), in CSC or
    /// CSR: for a symmetric matrix the two layouts coincide, so either is
    /// read the same way. Only the entries that fall in the upper triangle
    /// of `PAPᵀ` are used; the mirror entries are ignored, so **symmetry is
    /// not checked** (of values or of pattern). Values are not read.
    ///
    /// Cost: AMD ordering (about `O(nnz(A))` in practice), elimination tree
    /// `O(nnz(A) α(n))`, structure of `L` `O(nnz(L))`.
    ///
    /// # Errors
    /// - [`SparseError::NotSquare`] if `a` is not square.
    /// - [`SparseError::TooLarge`] if the dimension does not fit in `u32`.
    pub fn analyze(a: &CsMat<f64>) -> Result<LdltSymbolic, SparseError> {
        let (rows, cols) = a.shape();
        if rows != cols {
            return Err(SparseError::NotSquare { rows, cols });
        }
        let n = rows;
        if n >= NONE as usize {
            return Err(SparseError::TooLarge { dim: n });
        }
        let indptr = a.proper_indptr();
        let indices = a.indices();
        let (perm, iperm) = amd_order(n, &indptr, indices);

        // Gather plan for the upper triangle of C = PAPᵀ, column by column.
        // Entry (i, j) of A goes to (iperm[i], iperm[j]); of each mirrored
        // pair exactly one orientation has row <= column.
        let mut c_ptr = vec![0usize; n + 1];
        for j in 0..n {
            let pj = iperm[j];
            for &i in &indices[indptr[j]..indptr[j + 1]] {
                if iperm[i] <= pj {
                    c_ptr[pj as usize + 1] += 1;
                }
            }
        }
        for k in 0..n {
            c_ptr[k + 1] += c_ptr[k];
        }
        let mut fill = c_ptr[..n].to_vec();
        let mut c_row = vec![0u32; c_ptr[n]];
        let mut c_src = vec![0usize; c_ptr[n]];
        for j in 0..n {
            let pj = iperm[j];
            for q in indptr[j]..indptr[j + 1] {
                let pi = iperm[indices[q]];
                if pi <= pj {
                    let slot = &mut fill[pj as usize];
                    c_row[*slot] = pi;
                    c_src[*slot] = q;
                    *slot += 1;
                }
            }
        }

        let parent = elimination_tree(n, &c_ptr, &c_row);
        let (l_colptr, l_rowind) = lower_structure(n, &c_ptr, &c_row, &parent);
        let (r_ptr, r_col) = transpose_structure(n, &l_colptr, &l_rowind);

        Ok(LdltSymbolic {
            n,
            perm,
            parent,
            l_colptr,
            l_rowind,
            r_ptr,
            r_col,
            c_ptr,
            c_row,
            c_src,
            a_indptr: indptr.to_vec(),
            a_indices: indices.to_vec(),
        })
    }

    /// The dimension `n` of the analyzed `n × n` matrix.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Entries of `L` strictly below the diagonal (its unit diagonal is not stored).
    pub fn nnz_l(&self) -> usize {
        self.l_colptr[self.n]
    }

    /// The fill-reducing permutation: `permutation()[k]` is the original
    /// row/column eliminated `k`-th.
    pub fn permutation(&self) -> &[u32] {
        &self.perm
    }

    /// The elimination tree of `PAPᵀ` (permuted numbering): `etree()[k]` is
    /// the parent of `k`, or `None` for a root.
    pub fn etree(&self) -> impl Iterator<Item = Option<usize>> + '_ {
        self.parent.iter().map(|&p| (p != NONE).then_some(p as usize))
    }

    /// Whether `a` has exactly the analyzed pattern (shape, pointers, indices).
    /// Cost `O(nnz(A))`, no allocation for an owned matrix.
    pub fn matches_pattern(&self, a: &CsMat<f64>) -> bool {
        a.shape() == (self.n, self.n)
            && a.indices() == self.a_indices.as_slice()
            && *a.proper_indptr() == *self.a_indptr.as_slice()
    }
}

/// AMD ordering of the (symmetrized) pattern. Returns `(perm, iperm)`.
fn amd_order(n: usize, indptr: &[usize], indices: &[usize]) -> (Vec<u32>, Vec<u32>) {
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    // `amd::order` symmetrizes A + Aᵀ itself and tolerates unsorted or
    // duplicate indices. It rejects only malformed compressed storage, which
    // a `CsMat` cannot be; should it ever fail we fall back to the identity,
    // which is correct, only slower.
    // `amd` (0.2) also underflows computing `nnz − n` when there are fewer
    // stored entries than columns; AMD ignores the diagonal, so adding it
    // changes nothing but the arithmetic.
    let with_diagonal;
    let (indptr, indices) = if indptr[n] < n {
        with_diagonal = pattern_with_diagonal(n, indptr, indices);
        (&with_diagonal.0[..], &with_diagonal.1[..])
    } else {
        (indptr, indices)
    };
    let perm: Vec<usize> = match amd::order::<usize>(n, indptr, indices, &amd::Control::default()) {
        Ok((p, _, _)) if p.len() == n => p,
        _ => (0..n).collect(),
    };
    let mut iperm = vec![NONE; n];
    for (k, &i) in perm.iter().enumerate() {
        iperm[i] = k as u32;
    }
    if iperm.contains(&NONE) {
        // Not a permutation (cannot happen for a valid AMD result): identity.
        return ((0..n as u32).collect(), (0..n as u32).collect());
    }
    (perm.into_iter().map(|i| i as u32).collect(), iperm)
}

/// The pattern with every diagonal entry present, each column sorted.
fn pattern_with_diagonal(n: usize, indptr: &[usize], indices: &[usize]) -> (Vec<usize>, Vec<usize>) {
    let mut ptr = Vec::with_capacity(n + 1);
    let mut ind = Vec::with_capacity(indptr[n] + n);
    ptr.push(0);
    for j in 0..n {
        let start = ind.len();
        ind.extend_from_slice(&indices[indptr[j]..indptr[j + 1]]);
        if !ind[start..].contains(&j) {
            ind.push(j);
        }
        ind[start..].sort_unstable();
        ptr.push(ind.len());
    }
    (ptr, ind)
}

/// Elimination tree of the symmetric matrix whose upper triangle is given
/// by columns (`c_ptr`, `c_row`), by Liu's algorithm with path compression
/// through `ancestor` (Davis, *Direct Methods for Sparse Linear Systems*, §4.1).
fn elimination_tree(n: usize, c_ptr: &[usize], c_row: &[u32]) -> Vec<u32> {
    let mut parent = vec![NONE; n];
    let mut ancestor = vec![NONE; n];
    for k in 0..n {
        for &r in &c_row[c_ptr[k]..c_ptr[k + 1]] {
            // Climb from r towards the root of its current subtree, pointing
            // every visited node's ancestor at k; the root's parent becomes k.
            let mut i = r;
            while i != NONE && (i as usize) < k {
                let next = ancestor[i as usize];
                ancestor[i as usize] = k as u32;
                if next == NONE {
                    parent[i as usize] = k as u32;
                }
                i = next;
            }
        }
    }
    parent
}

/// Exact column structure of the strictly lower triangle of `L`.
///
/// Row `k` of `L` is the set of nodes on the etree paths from each `r < k`
/// with `c[r, k] != 0` up to `k` (the "row subtree"), so walking those
/// paths with a per-row mark visits every entry once: `O(nnz(L))`. One pass
/// counts, the second fills; rows come out ascending within each column
/// because `k` increases.
fn lower_structure(n: usize, c_ptr: &[usize], c_row: &[u32], parent: &[u32]) -> (Vec<usize>, Vec<u32>) {
    let mut mark = vec![NONE; n];
    let mut colptr = vec![0usize; n + 1];
    for_each_row_entry(n, c_ptr, c_row, parent, &mut mark, |_, i| colptr[i + 1] += 1);
    for k in 0..n {
        colptr[k + 1] += colptr[k];
    }
    let mut next = colptr[..n].to_vec();
    let mut rowind = vec![0u32; colptr[n]];
    mark.fill(NONE);
    for_each_row_entry(n, c_ptr, c_row, parent, &mut mark, |k, i| {
        rowind[next[i]] = k as u32;
        next[i] += 1;
    });
    (colptr, rowind)
}

/// Calls `f(k, i)` once for every entry `L[k, i]`, `i < k`, in increasing `k`.
fn for_each_row_entry(
    n: usize,
    c_ptr: &[usize],
    c_row: &[u32],
    parent: &[u32],
    mark: &mut [u32],
    mut f: impl FnMut(usize, usize),
) {
    for k in 0..n {
        mark[k] = k as u32;
        for &r in &c_row[c_ptr[k]..c_ptr[k + 1]] {
            let mut i = r as usize;
            // Every r < k has k as an etree ancestor, so the climb stops at
            // k (marked) at the latest.
            while mark[i] != k as u32 {
                f(k, i);
                mark[i] = k as u32;
                i = parent[i] as usize;
            }
        }
    }
}

/// Row-wise copy of a column-compressed structure (a counting-sort
/// transpose), columns ascending within each row.
fn transpose_structure(n: usize, colptr: &[usize], rowind: &[u32]) -> (Vec<usize>, Vec<u32>) {
    let mut r_ptr = vec![0usize; n + 1];
    for &r in rowind {
        r_ptr[r as usize + 1] += 1;
    }
    for k in 0..n {
        r_ptr[k + 1] += r_ptr[k];
    }
    let mut next = r_ptr[..n].to_vec();
    let mut r_col = vec![0u32; rowind.len()];
    for i in 0..n {
        for &r in &rowind[colptr[i]..colptr[i + 1]] {
            r_col[next[r as usize]] = i as u32;
            next[r as usize] += 1;
        }
    }
    (r_ptr, r_col)
}

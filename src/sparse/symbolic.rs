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
/// - the column counts of `L` (so the numeric phase sizes `L` exactly once);
///   its row structure is not stored: the numeric phase walks each row's
///   etree paths again ([`RowPatterns`]), which costs `O(nnz(L))` per
///   factorization against `Σ_j |L_{*j}|²` for the numbers, and saves 4
///   bytes per entry of `L` (a quarter of a factorization's memory);
/// - a gather plan: for each column `k` of the upper triangle of `PAPᵀ`,
///   which stored entries of `A` land in which row;
/// - a copy of `A`'s pattern, so `refactor` can reject a different one.
///
/// Memory is `O(nnz(A) + n)`: 16 bytes per stored entry of `A`.
#[derive(Clone, Debug)]
pub struct LdltSymbolic {
    pub(crate) n: usize,
    pub(crate) perm: Vec<u32>,
    pub(crate) parent: Vec<u32>,
    /// Column pointers of strict-lower `L` (length `n + 1`).
    pub(crate) l_colptr: Vec<usize>,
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
    /// and structure of `L` `O(nnz(L))`.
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

        let (parent, l_colptr) = lower_structure(n, &c_ptr, &c_row);

        Ok(LdltSymbolic {
            n,
            perm,
            parent,
            l_colptr,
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

/// The elimination tree and the column counts of `L`, from one walk over
/// every row's pattern ([`RowPatterns`]): a node reached with no parent yet
/// is a root of the forest of columns `< k` and gets parent `k` (Davis,
/// LDL's symbolic pass, 2005). `O(nnz(L))`. Returns `(parent, l_colptr)`.
fn lower_structure(n: usize, c_ptr: &[usize], c_row: &[u32]) -> (Vec<u32>, Vec<usize>) {
    let mut parent = vec![NONE; n];
    let mut colptr = vec![0usize; n + 1];
    let mut rows = RowPatterns::new(n);
    for k in 0..n {
        let pattern = rows.of_row(k, &c_row[c_ptr[k]..c_ptr[k + 1]], |i| {
            if parent[i] == NONE {
                parent[i] = k as u32;
            }
            parent[i]
        });
        for &i in pattern {
            colptr[i as usize + 1] += 1;
        }
    }
    for k in 0..n {
        colptr[k + 1] += colptr[k];
    }
    (parent, colptr)
}

/// Scratch for the patterns of the rows of `L`, one row at a time.
///
/// Row `k` of strict-lower `L` is the set of nodes on the etree paths from
/// each `r < k` with `c[r, k] != 0` up to `k` (the "row subtree"), so
/// walking those paths with a per-row mark visits each entry once. The
/// columns come out in a *topological* order of the row subtree (every
/// column before its etree ancestors), which the up-looking numeric phase
/// needs: each path found, itself ascending, goes in front of the paths
/// found before it, because it ends below one of them.
#[derive(Clone, Debug)]
pub(crate) struct RowPatterns {
    mark: Vec<u32>,
    /// Row `k` in discovery order, and where each path starts in it.
    found: Vec<u32>,
    path_starts: Vec<usize>,
    pattern: Vec<u32>,
}

impl RowPatterns {
    pub(crate) fn new(n: usize) -> Self {
        RowPatterns { mark: vec![NONE; n], found: Vec::with_capacity(n), path_starts: Vec::with_capacity(n), pattern: Vec::with_capacity(n) }
    }

    /// Forgets every mark (before walking the rows again from row 0).
    pub(crate) fn reset(&mut self) {
        self.mark.fill(NONE);
    }

    /// The pattern of row `k` (rows must come in increasing order since the
    /// last [`Self::reset`]), given the rows `upper` (all `< k`) of column
    /// `k` of `PAPᵀ`'s upper triangle and the etree `parent` of a node.
    pub(crate) fn of_row(&mut self, k: usize, upper: &[u32], mut parent: impl FnMut(usize) -> u32) -> &[u32] {
        self.mark[k] = k as u32;
        self.found.clear();
        self.path_starts.clear();
        for &r in upper {
            self.path_starts.push(self.found.len());
            let mut i = r as usize;
            // Every r < k has k as an etree ancestor, so the climb stops at
            // k (marked) at the latest.
            while self.mark[i] != k as u32 {
                self.found.push(i as u32);
                self.mark[i] = k as u32;
                i = parent(i) as usize;
            }
        }
        self.pattern.clear();
        let mut end = self.found.len();
        for &start in self.path_starts.iter().rev() {
            self.pattern.extend_from_slice(&self.found[start..end]);
            end = start;
        }
        &self.pattern
    }
}

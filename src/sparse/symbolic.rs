//! The symbolic phase: fill-reducing ordering, elimination tree, column
//! counts, the supernode partition of `L` with each supernode's row
//! structure, and the plan that gathers `A`'s values into `PAPᵀ`.
//!
//! Everything here depends on the sparsity pattern only, so one analysis
//! serves every matrix with that pattern (every Newton step of a flow).

use super::{CsMat, SparseError};

/// "No parent" in the elimination tree (a root), "no supernode" in lists.
pub(crate) const NONE: u32 = u32::MAX;

/// Relaxed amalgamation (Ashcraft & Grimes 1989, "The influence of relaxed
/// supernode partitions on the multifrontal method"): a supernode is merged
/// into its parent when the merged block stores at most this fraction of
/// explicit zeros, for merged widths up to the given number of columns
/// (the last entry applies to any width). Narrow supernodes gain the most
/// (their per-supernode overhead — linking, index maps, one scatter per
/// descendant — is paid per column of work), wide ones already run the dense
/// kernels at full speed, so they may add fewer zeros.
const RELAX: [(usize, f64); 4] = [(4, 1.0), (16, 0.5), (48, 0.1), (usize::MAX, 0.05)];

/// The reusable, pattern-only part of an LDLᵀ factorization of `PAPᵀ`.
///
/// Built by [`LdltSymbolic::analyze`]; consumed (shared) by
/// [`Ldlt::from_symbolic`](super::Ldlt::from_symbolic). Holds:
///
/// - the permutation `perm` (`perm[k]` = original index of the `k`-th
///   pivot): AMD's order, renumbered by a postorder of its elimination tree
///   (same fill, same operation count, but every supernode is a run of
///   consecutive columns and the biggest child comes right before its parent);
/// - the elimination tree of `PAPᵀ` and the number of entries of `L`;
/// - the supernodes: runs of consecutive columns of `L` stored as one dense
///   block, with one list of row indices per supernode (Liu, Ng & Peyton
///   1993, "On finding supernodes for sparse matrix computations"), relaxed
///   by amalgamation (a child merged into its parent when that adds few zeros);
/// - a gather plan: for each column `k` of the lower triangle of `PAPᵀ`,
///   which stored entries of `A` land in which row;
/// - a copy of `A`'s pattern, so `refactor` can reject a different one.
///
/// Memory is `O(nnz(A) + n)`: 16 bytes per stored entry of `A`, plus 4 bytes
/// per row index of a supernode (about `n` to `2n` of them for a mesh).
#[derive(Clone, Debug)]
pub struct LdltSymbolic {
    pub(crate) n: usize,
    pub(crate) perm: Vec<u32>,
    pub(crate) parent: Vec<u32>,
    /// Entries of `L` strictly below the diagonal (amalgamation zeros not counted).
    pub(crate) nnz_l: usize,
    /// First column of each supernode, and `n` at the end (length `ns + 1`).
    pub(crate) sn_cols: Vec<u32>,
    /// Where each supernode's rows start in `sn_rows` (length `ns + 1`).
    pub(crate) sn_rows_ptr: Vec<usize>,
    /// Rows of each supernode, ascending: its own columns first, then the
    /// rows below its diagonal block.
    pub(crate) sn_rows: Vec<u32>,
    /// Where each supernode's block starts in the values (length `ns + 1`):
    /// the block of a supernode with `k` columns and `m` rows is `m × k`,
    /// column-major (its diagonal block's upper triangle unused).
    pub(crate) sn_vals_ptr: Vec<usize>,
    /// The supernode of each column.
    pub(crate) col_super: Vec<u32>,
    /// The largest `m · k` of a supernode: bounds the update workspace.
    pub(crate) max_block: usize,
    /// The most rows of a supernode.
    pub(crate) max_rows: usize,
    /// Column pointers of the lower triangle (with diagonal) of `PAPᵀ`.
    pub(crate) c_ptr: Vec<usize>,
    /// Permuted row index `r >= k` of each gathered entry.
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
    /// read the same way. Only the entries that fall in the lower triangle
    /// of `PAPᵀ` are used; the mirror entries are ignored, so **symmetry is
    /// not checked** (of values or of pattern). Values are not read.
    ///
    /// Cost: AMD ordering (about `O(nnz(A))` in practice), elimination tree
    /// and column counts `O(nnz(L))`, supernodes and their row lists
    /// `O(nnz(A) + Σ_s m_s log m_s)` (`m_s` the rows of supernode `s`).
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
        let (amd_perm, amd_iperm) = amd_order(n, &indptr, indices);
        // Column k of the upper triangle of A's AMD permutation, rows < k,
        // from one sequential pass over A: the etree walk then reads it in
        // order, where reading A's columns in the permuted order would jump
        // around A (measured 5–10% of the analysis at 180k unknowns).
        let mut up_ptr = vec![0usize; n + 1];
        for j in 0..n {
            let pj = amd_iperm[j];
            for &i in &indices[indptr[j]..indptr[j + 1]] {
                if amd_iperm[i] < pj {
                    up_ptr[pj as usize + 1] += 1;
                }
            }
        }
        for k in 0..n {
            up_ptr[k + 1] += up_ptr[k];
        }
        let mut up_row = vec![0u32; up_ptr[n]];
        let mut fill = up_ptr[..n].to_vec();
        for j in 0..n {
            let pj = amd_iperm[j];
            for &i in &indices[indptr[j]..indptr[j + 1]] {
                let pi = amd_iperm[i];
                if pi < pj {
                    up_row[fill[pj as usize]] = pi;
                    fill[pj as usize] += 1;
                }
            }
        }
        drop(fill);
        let (amd_parent, amd_counts) = etree_and_counts(&up_ptr, &up_row);
        drop((up_ptr, up_row));

        // Renumber by a postorder of the etree: an equivalent ordering (the
        // same L up to symmetric permutation), in which every subtree is a
        // run of consecutive columns, so supernodes are too.
        let post = postorder(&amd_parent, &amd_counts);
        let mut new_of = vec![0u32; n];
        for (new, &old) in post.iter().enumerate() {
            new_of[old as usize] = new as u32;
        }
        let perm: Vec<u32> = post.iter().map(|&old| amd_perm[old as usize]).collect();
        let parent: Vec<u32> = post
            .iter()
            .map(|&old| match amd_parent[old as usize] {
                NONE => NONE,
                p => new_of[p as usize],
            })
            .collect();
        let counts: Vec<u32> = post.iter().map(|&old| amd_counts[old as usize]).collect();
        drop((amd_parent, amd_counts, post));
        let mut iperm = amd_iperm;
        for (k, &i) in perm.iter().enumerate() {
            iperm[i as usize] = k as u32;
        }
        drop(new_of);

        // Gather plan for the lower triangle of C = PAPᵀ, column by column.
        // Entry (i, j) of A goes to (iperm[i], iperm[j]); of each mirrored
        // pair exactly one orientation has row >= column.
        let mut c_ptr = vec![0usize; n + 1];
        for j in 0..n {
            let pj = iperm[j];
            for &i in &indices[indptr[j]..indptr[j + 1]] {
                if iperm[i] >= pj {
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
                if pi >= pj {
                    let slot = &mut fill[pj as usize];
                    c_row[*slot] = pi;
                    c_src[*slot] = q;
                    *slot += 1;
                }
            }
        }
        drop(fill);

        let sn_cols = supernodes(&parent, &counts);
        let nnz_l = counts.iter().map(|&c| c as usize).sum();
        let mut symbolic = LdltSymbolic {
            n,
            perm,
            parent,
            nnz_l,
            sn_cols,
            sn_rows_ptr: Vec::new(),
            sn_rows: Vec::new(),
            sn_vals_ptr: Vec::new(),
            col_super: Vec::new(),
            max_block: 0,
            max_rows: 0,
            c_ptr,
            c_row,
            c_src,
            a_indptr: indptr.to_vec(),
            a_indices: indices.to_vec(),
        };
        symbolic.supernode_rows();
        Ok(symbolic)
    }

    /// The row lists of the supernodes (and the block layout they imply).
    ///
    /// The rows of supernode `s` below its columns `f..=l` are those of the
    /// columns of `C` in `s` and those of the child supernodes, above `l`
    /// (the structure of a column of `L` is its column of `C` plus its etree
    /// children's, minus itself: Liu 1990, "The role of elimination trees").
    /// Children have smaller numbers (postorder), so one pass in order works.
    fn supernode_rows(&mut self) {
        let n = self.n;
        let ns = self.sn_cols.len() - 1;
        let mut col_super = vec![0u32; n];
        for s in 0..ns {
            col_super[self.sn_cols[s] as usize..self.sn_cols[s + 1] as usize].fill(s as u32);
        }
        // Children lists of the supernodal tree.
        let (mut head, mut next) = (vec![NONE; ns], vec![NONE; ns]);
        for s in (0..ns).rev() {
            let last = self.sn_cols[s + 1] as usize - 1;
            if self.parent[last] != NONE {
                let p = col_super[self.parent[last] as usize] as usize;
                next[s] = head[p];
                head[p] = s as u32;
            }
        }
        let mut mark = vec![NONE; n];
        let mut rows_ptr = Vec::with_capacity(ns + 1);
        let mut vals_ptr = Vec::with_capacity(ns + 1);
        let mut rows: Vec<u32> = Vec::with_capacity(2 * n);
        rows_ptr.push(0);
        vals_ptr.push(0);
        let (mut max_block, mut max_rows) = (0, 0);
        for s in 0..ns {
            let (f, l1) = (self.sn_cols[s], self.sn_cols[s + 1]);
            let start = rows.len();
            rows.extend(f..l1);
            for j in f..l1 {
                mark[j as usize] = s as u32;
            }
            let below = rows.len();
            let mut add = |r: u32, rows: &mut Vec<u32>| {
                if mark[r as usize] != s as u32 {
                    mark[r as usize] = s as u32;
                    rows.push(r);
                }
            };
            for j in f as usize..l1 as usize {
                for &r in &self.c_row[self.c_ptr[j]..self.c_ptr[j + 1]] {
                    add(r, &mut rows);
                }
            }
            let mut c = head[s];
            while c != NONE {
                let (cs, ce) = (rows_ptr[c as usize], rows_ptr[c as usize + 1]);
                for q in cs..ce {
                    let r = rows[q];
                    if r >= l1 {
                        add(r, &mut rows);
                    }
                }
                c = next[c as usize];
            }
            rows[below..].sort_unstable();
            let (m, k) = (rows.len() - start, (l1 - f) as usize);
            max_block = max_block.max(m * k);
            max_rows = max_rows.max(m);
            rows_ptr.push(rows.len());
            vals_ptr.push(vals_ptr[s] + m * k);
        }
        rows.shrink_to_fit();
        self.sn_rows_ptr = rows_ptr;
        self.sn_rows = rows;
        self.sn_vals_ptr = vals_ptr;
        self.col_super = col_super;
        self.max_block = max_block;
        self.max_rows = max_rows;
    }

    /// The dimension `n` of the analyzed `n × n` matrix.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Entries of `L` strictly below the diagonal (its unit diagonal is not
    /// stored): the structural nonzeros, which do not depend on the supernode
    /// partition. The zeros that amalgamation stores explicitly are not
    /// counted; [`Self::stored_entries`] counts the storage.
    pub fn nnz_l(&self) -> usize {
        self.nnz_l
    }

    /// Values the factorization stores for `L` and `D`: every supernode's
    /// dense block, including its diagonal block (upper triangle unused) and
    /// the explicit zeros of relaxed amalgamation. 8 bytes each.
    pub fn stored_entries(&self) -> usize {
        self.sn_vals_ptr.last().copied().unwrap_or(0)
    }

    /// The number of supernodes (runs of columns of `L` stored as one block).
    pub fn supernode_count(&self) -> usize {
        self.sn_cols.len() - 1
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

    /// Supernode `s`: its first column, its number of columns `k`, its rows
    /// (`m` of them, the `k` own columns first) and the range of its `m × k`
    /// column-major block in the values.
    #[inline]
    pub(crate) fn supernode(&self, s: usize) -> (usize, usize, &[u32], std::ops::Range<usize>) {
        let f = self.sn_cols[s] as usize;
        let k = self.sn_cols[s + 1] as usize - f;
        let rows = &self.sn_rows[self.sn_rows_ptr[s]..self.sn_rows_ptr[s + 1]];
        (f, k, rows, self.sn_vals_ptr[s]..self.sn_vals_ptr[s + 1])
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

/// The elimination tree and the column counts of `L` (entries below the
/// diagonal), given the upper triangle of the permuted matrix by columns
/// (rows `r < k` of column `k`), from one walk over every row's pattern:
/// row `k` of `L` is the set of nodes on the etree paths from each `r < k`
/// with `c_rk != 0` up to `k`, and a node reached with no parent yet is a
/// root of the forest of columns `< k`, so it gets parent `k` (Davis, LDL's
/// symbolic pass, 2005). `O(nnz(L))`. Returns `(parent, counts)`.
fn etree_and_counts(up_ptr: &[usize], up_row: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let n = up_ptr.len() - 1;
    let mut parent = vec![NONE; n];
    let mut counts = vec![0u32; n];
    let mut mark = vec![NONE; n];
    for k in 0..n {
        mark[k] = k as u32;
        for &r in &up_row[up_ptr[k]..up_ptr[k + 1]] {
            let mut r = r as usize;
            // Every r < k has k as an etree ancestor, so the climb stops at
            // k (marked) at the latest.
            while mark[r] != k as u32 {
                if parent[r] == NONE {
                    parent[r] = k as u32;
                }
                counts[r] += 1;
                mark[r] = k as u32;
                r = parent[r] as usize;
            }
        }
    }
    (parent, counts)
}

/// A postorder of the forest `parent`: `post[new] = old`. Among the
/// children of a node, the one with the most entries in its column goes
/// last, right before the parent: it is the only one that can share a
/// supernode with it (a child's column has at most the parent's entries
/// plus one), as CHOLMOD's weighted postorder arranges too.
fn postorder(parent: &[u32], counts: &[u32]) -> Vec<u32> {
    let n = parent.len();
    let mut best = vec![NONE; n];
    for j in 0..n {
        let p = parent[j];
        if p != NONE && (best[p as usize] == NONE || counts[j] > counts[best[p as usize] as usize]) {
            best[p as usize] = j as u32;
        }
    }
    // Children lists, the best child at the tail: it is prepended first.
    let (mut head, mut next) = (vec![NONE; n], vec![NONE; n]);
    let mut link = |j: usize| {
        let p = parent[j] as usize;
        next[j] = head[p];
        head[p] = j as u32;
    };
    for j in 0..n {
        if parent[j] != NONE && best[parent[j] as usize] == j as u32 {
            link(j);
        }
    }
    for j in (0..n).rev() {
        if parent[j] != NONE && best[parent[j] as usize] != j as u32 {
            link(j);
        }
    }
    drop(best);
    let mut post = Vec::with_capacity(n);
    let mut stack: Vec<u32> = Vec::new();
    for (root, &p) in parent.iter().enumerate() {
        if p != NONE {
            continue;
        }
        stack.push(root as u32);
        while let Some(&top) = stack.last() {
            let child = head[top as usize];
            if child == NONE {
                stack.pop();
                post.push(top);
            } else {
                // Unlink the child as it is entered, so `head` walks the list.
                head[top as usize] = next[child as usize];
                stack.push(child);
            }
        }
    }
    post
}

/// The supernode partition, as the first column of each supernode (and `n`):
/// columns `j` and `j + 1` share a supernode when `j + 1` is `j`'s parent and
/// column `j` has exactly one more entry (so their structures are the same
/// below the diagonal block: Liu, Ng & Peyton 1993), then a child supernode
/// is merged into its parent when they are consecutive and the merged block
/// would hold few explicit zeros ([`RELAX`]; Ashcraft & Grimes 1989).
fn supernodes(parent: &[u32], counts: &[u32]) -> Vec<u32> {
    let n = parent.len();
    let mut first = Vec::new();
    for j in 0..n {
        if j == 0 || !(parent[j - 1] == j as u32 && counts[j - 1] == counts[j] + 1) {
            first.push(j as u32);
        }
    }
    let ns = first.len();
    first.push(n as u32);
    // Per group of merged supernodes (keyed by its first supernode): width,
    // rows below its last column (a child's rows are among its parent's, so
    // those of the last supernode), and structural nonzeros including the
    // diagonal.
    let mut width: Vec<usize> = (0..ns).map(|s| (first[s + 1] - first[s]) as usize).collect();
    let mut below: Vec<usize> = (0..ns).map(|s| counts[first[s + 1] as usize - 1] as usize).collect();
    let mut nonzeros: Vec<usize> =
        (0..ns).map(|s| (first[s]..first[s + 1]).map(|j| counts[j as usize] as usize + 1).sum()).collect();
    let mut starts = vec![true; ns];
    // From the top down, so a parent's group is complete when its child is
    // considered: the group right after supernode s starts at s + 1.
    for s in (0..ns.saturating_sub(1)).rev() {
        let last = first[s + 1] as usize - 1;
        // Consecutive, and the parent of s's last column is in supernode s + 1.
        let p = parent[last];
        if p == NONE || p >= first[s + 2] {
            continue;
        }
        let k = width[s] + width[s + 1];
        let stored = k * (k + 1) / 2 + k * below[s + 1];
        let zeros = stored - nonzeros[s] - nonzeros[s + 1];
        let limit = RELAX.iter().find(|&&(w, _)| k <= w).map_or(0.0, |&(_, z)| z);
        if zeros as f64 <= limit * stored as f64 {
            width[s] = k;
            below[s] = below[s + 1];
            nonzeros[s] += nonzeros[s + 1];
            starts[s + 1] = false;
        }
    }
    let mut sn_cols: Vec<u32> = (0..ns).filter(|&s| starts[s]).map(|s| first[s]).collect();
    sn_cols.push(n as u32);
    sn_cols
}

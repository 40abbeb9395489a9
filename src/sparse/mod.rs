//! Sparse symmetric linear algebra: triplets → CSC → LDLᵀ → solve.
//!
//! Every stage of the pipeline ends in a sparse symmetric solve: the cross
//! field's smoothness energy, the Newton step of the Ricci flow (whose
//! Hessian is a cotan Laplacian), the Poisson problems of the
//! parameterization. This module factors them with a fill-reducing
//! supernodal LDLᵀ written for the crate (no dense matrix of `A`'s size is
//! ever formed):
//!
//! ```text
//!  TriMat ──to_csc()──► CsMat ──analyze──► LdltSymbolic ──factor──► Ldlt ──solve──► x
//!  (sums duplicates)    (full sym.)  AMD + postorder,   (values)    L by supernodes,  P,L,D,Lᵀ,Pᵀ
//!                                    etree, counts,        ▲        D
//!                                    supernodes + rows     └── refactor (same pattern)
//! ```
//!
//! - [`LdltSymbolic::analyze`] looks at the pattern only: the AMD ordering
//!   (the `amd` crate, Amestoy–Davis–Duff) renumbered by a postorder of its
//!   elimination tree (same fill), the column counts of `L`, and the
//!   *supernodes*: runs of consecutive columns of `L` with the same
//!   structure below their diagonal block (Liu, Ng & Peyton 1993), merged
//!   with their parent when that adds few explicit zeros (relaxed
//!   amalgamation, Ashcraft & Grimes 1989). Each supernode's rows are listed
//!   once, so `L` is allocated once as one dense block per supernode.
//! - [`Ldlt::from_symbolic`] / [`Ldlt::factor`] compute `PAPᵀ = L D Lᵀ`
//!   left-looking by supernodes (Ng & Peyton 1993): each supernode gathers
//!   its columns of `PAPᵀ`, subtracts one dense product `L_d D_d L_dᵀ` per
//!   descendant supernode `d` that reaches it, then factors its block densely
//!   (`dense.rs`: plain-Rust kernels that LLVM vectorizes). [`Ldlt::refactor`]
//!   redoes only this numeric pass for new values on the same pattern.
//! - [`Ldlt::solve`] applies `x = Pᵀ L⁻ᵀ D⁻¹ L⁻¹ P b`, a dense triangular
//!   solve and a dense matrix–vector product per supernode.
//!
//! # A worked example
//!
//! The "star" `A = [[4, 1, 1], [1, 3, 0], [1, 0, 2]]`: vertex 0 is joined
//! to vertices 1 and 2, which are not joined to each other.
//!
//! Eliminating the hub 0 first couples 1 and 2: the Schur complement
//! `[[3 − 1/4, −1/4], [−1/4, 2 − 1/4]]` is full, so `L` gets a *fill-in*
//! entry `L₂₁` (3 entries below the diagonal). Eliminating the leaves first
//! creates none: with the order 1, 2, 0 the pivots are `d = (3, 2, 4 − 1/3 − 1/2 = 19/6)`
//! and `L` has just the two entries of row 0, `1/3` (column 1) and `1/2`
//! (column 2), in the original numbering.
//! Minimum degree ordering finds such orders; whichever order it picks here,
//! it keeps a leaf before the hub, so `nnz(L) = 2`, and the product of the
//! pivots is `det A = 19` whatever the order. With `x = (1, 2, 3)`,
//! `b = A x = (9, 7, 7)`:
//!
//! ```
//! use ricciquad::sparse::{Ldlt, PivotCheck, TriMat};
//! let mut t = TriMat::new((3, 3));
//! for (i, j, v) in [(0, 0, 4.0), (1, 1, 3.0), (2, 2, 2.0), (0, 1, 1.0), (1, 0, 1.0), (0, 2, 1.0), (2, 0, 1.0)] {
//!     t.add_triplet(i, j, v);
//! }
//! let a = t.to_csc(); // full symmetric storage: both (0,1) and (1,0)
//! let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
//! assert_eq!(ldlt.nnz_l(), 2); // no fill-in
//! let det: f64 = ldlt.d().iter().product();
//! assert!((det - 19.0).abs() < 1e-12);
//! assert_eq!(ldlt.inertia().positive, 3);
//! let x = ldlt.solve(&[9.0, 7.0, 7.0]);
//! for (xi, ei) in x.iter().zip([1.0, 2.0, 3.0]) {
//!     assert!((xi - ei).abs() < 1e-12);
//! }
//! ```
//!
//! # Input and invariants
//!
//! - **Full symmetric storage.** `A` must store both `(i, j)` and `(j, i)`,
//!   CSC or CSR (for a symmetric matrix the two layouts are the same arrays,
//!   so both are read identically). Only the entries that land in the lower
//!   triangle of `PAPᵀ` are read.
//! - **Not checked: symmetry.** Neither the values nor the pattern are
//!   tested for symmetry; of a mirrored pair, one entry is used and the other
//!   ignored, and which one depends on the ordering. An unsymmetric input
//!   gives a wrong answer, not an error.
//! - **Always checked:** squareness ([`SparseError::NotSquare`]), finite
//!   values ([`SparseError::NonFinite`]), the pivots per [`PivotCheck`]
//!   (relative tolerance [`PIVOT_TOLERANCE`]), the pattern on `refactor`
//!   ([`SparseError::PatternMismatch`]: same shape, pointers and indices),
//!   right-hand side lengths (`try_solve*`, or a panic in `solve*`).
//! - **Duplicates** in a `TriMat` are summed by `TriMat::to_csc()` (see
//!   [`csc_from_triplets`]); an explicitly stored zero stays in the pattern,
//!   which keeps a Newton loop's pattern fixed when a weight happens to vanish.
//! - **No pivoting.** The order is fixed by the pattern, so the matrix must
//!   be positive definite ([`PivotCheck::PositiveDefinite`]) or symmetric
//!   quasi-definite ([`PivotCheck::NonZero`]); a general indefinite matrix
//!   may fail with a zero pivot or lose accuracy.
//!
//! # Costs
//!
//! With `n` the dimension and `|L_j|` the entries of column `j` of `L`:
//! analysis is AMD plus `O(nnz(A) + nnz(L))`; the numeric pass costs
//! `Σ_j |L_j|²` multiply–adds (the few explicit zeros of amalgamation
//! included), nearly all inside dense matrix–matrix products, and no
//! allocation; a solve `O(n + nnz(L))`. Memory: 8 bytes per stored entry of
//! `L` — each supernode's block is dense, its diagonal block's unused upper
//! triangle and the amalgamation zeros included
//! ([`LdltSymbolic::stored_entries`], about 1.2–1.5 × `nnz(L) + n` for mesh
//! Laplacians) — plus 4 bytes per row index of a supernode (about `n`),
//! one workspace the size of the largest supernode's block, and
//! `O(nnz(A) + n)`. For a 2D mesh Laplacian AMD gives `nnz(L) ≈ 20–70 n` at
//! 10⁴–2·10⁵ unknowns (see `bench/README.md` for timings).

mod dense;
mod error;
mod numeric;
mod symbolic;
#[cfg(test)]
mod tests;

pub use error::SparseError;
pub use numeric::{Inertia, Ldlt, PivotCheck, PIVOT_TOLERANCE};
pub use sprs::{CsMat, TriMat};
pub use symbolic::LdltSymbolic;

/// Solves `A x = b` for a symmetric positive definite `A` (full symmetric
/// storage): analyze, factor, solve, in one call. Keep an [`Ldlt`] instead
/// when solving repeatedly.
///
/// # Errors
/// [`SparseError::DimensionMismatch`] if `b.len()` differs from `A`'s size,
/// and everything [`Ldlt::factor`] reports with [`PivotCheck::PositiveDefinite`].
pub fn solve_spd(a: &CsMat<f64>, b: &[f64]) -> Result<Vec<f64>, SparseError> {
    if a.rows() == a.cols() && b.len() != a.rows() {
        return Err(SparseError::DimensionMismatch { expected: a.rows(), got: b.len() });
    }
    Ldlt::factor(a, PivotCheck::PositiveDefinite)?.try_solve(b)
}

/// Compresses `n × n` triplets to CSC, **summing duplicates** (this is
/// `TriMat::to_csc()`; assembling a stiffness matrix element by element
/// relies on it). Entries are stored sorted by row within each column.
///
/// # Panics
/// If `triplets` is not `n × n` (a programming error, not a data error).
pub fn csc_from_triplets(n: usize, triplets: &TriMat<f64>) -> CsMat<f64> {
    assert_eq!(triplets.shape(), (n, n), "csc_from_triplets: triplet shape");
    triplets.to_csc()
}

/// `y = A·x` for a symmetric `A` in full CSC storage (so that `A = Aᵀ` and
/// the column loop computes the product): the matrix–vector product of the
/// iterative solvers (conjugate gradients in the parameterization and in
/// the Ricci flow's inexact Newton steps).
pub fn symmetric_multiply(a: &CsMat<f64>, x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (j, column) in a.outer_iterator().enumerate() {
        let xj = x[j];
        for (i, &v) in column.iter() {
            y[i] += v * xj;
        }
    }
}

/// The Euclidean inner product `Σ a_i b_i`.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

//! The Newton system H δu = −g with H the gauge-reduced cotangent Laplacian,
//! solved by the crate's sparse LDLᵀ. The symbolic analysis (AMD ordering,
//! elimination tree, structure of L) depends only on the triangulation's
//! connectivity, so it is kept while no flip changes the pattern and only the
//! numeric factorization is redone. For the same reason the matrix is
//! assembled straight into a CSC pattern built once per connectivity
//! ([`HessianPattern`]) instead of sorting triplets every iteration.

use crate::error::Error;
use crate::mesh::{EdgeData, HalfedgeMesh, VertexData, VertexId};
use crate::sparse::{dot, symmetric_multiply, CsMat, Ldlt, PivotCheck};

/// No slot: the entry belongs to the pinned (gauge) vertex's row or column.
const NONE: usize = usize::MAX;

/// The CSC pattern of the cotangent Laplacian of one connectivity with the
/// pinned vertex's row and column removed, and where each edge's weight
/// goes. Full symmetric storage, rows sorted within each column; multi-edges
/// share their slots and self-loops have none (their terms cancel).
pub(crate) struct HessianPattern {
    /// Row of the reduced system per vertex (`NONE` for the pinned one).
    pub(crate) index: VertexData<usize>,
    indptr: Vec<usize>,
    indices: Vec<usize>,
    /// Per edge (a, b): slots of (a, a), (b, b), (a, b), (b, a).
    slots: EdgeData<[usize; 4]>,
}

impl HessianPattern {
    /// The pattern of `mesh` with vertex `pinned` dropped. O(E log valence).
    pub(crate) fn new(mesh: &HalfedgeMesh, pinned: VertexId) -> Self {
        let n = mesh.vertex_count();
        let index = VertexData::from_vec(
            mesh.vertices()
                .map(|v| match v.cmp(&pinned) {
                    std::cmp::Ordering::Less => v.idx(),
                    std::cmp::Ordering::Equal => NONE,
                    std::cmp::Ordering::Greater => v.idx() - 1,
                })
                .collect(),
        );
        let mut indptr = Vec::with_capacity(n);
        indptr.push(0);
        let mut indices = Vec::with_capacity(2 * mesh.edge_count() + n);
        let mut column = Vec::new();
        for v in mesh.vertices() {
            if index[v] == NONE {
                continue;
            }
            column.clear();
            column.push(index[v]);
            column.extend(mesh.outgoing(v).map(|h| index[mesh.head(h)]).filter(|&i| i != NONE));
            column.sort_unstable();
            column.dedup();
            indices.extend_from_slice(&column);
            indptr.push(indices.len());
        }
        let slot = |row: usize, col: usize| -> usize {
            if row == NONE || col == NONE {
                return NONE;
            }
            let range = indptr[col]..indptr[col + 1];
            range.start + indices[range].binary_search(&row).expect("every edge is in the pattern")
        };
        let slots = EdgeData::from_vec(
            mesh.edges()
                .map(|e| {
                    let [a, b] = mesh.edge_vertices(e).map(|v| index[v]);
                    if a == b {
                        [NONE; 4]
                    } else {
                        [slot(a, a), slot(b, b), slot(a, b), slot(b, a)]
                    }
                })
                .collect(),
        );
        HessianPattern { index, indptr, indices, slots }
    }

    /// Size of the reduced system.
    pub(crate) fn dim(&self) -> usize {
        self.indptr.len() - 1
    }

    /// The matrix with off-diagonal −w_e and diagonal Σ w_e for `weights`
    /// (one per edge of the connectivity the pattern was built for).
    pub(crate) fn assemble(&self, weights: &EdgeData<f64>) -> CsMat<f64> {
        let mut data = vec![0.0; self.indices.len()];
        for (e, &w) in weights.iter() {
            for (k, &s) in self.slots[e].iter().enumerate() {
                if s != NONE {
                    data[s] += if k < 2 { w } else { -w };
                }
            }
        }
        let n = self.dim();
        CsMat::new_csc((n, n), self.indptr.clone(), self.indices.clone(), data)
    }
}

/// Most conjugate gradient iterations tried with a stale preconditioner
/// before the matrix is factored instead; a numeric factorization costs
/// about as much as this many solves with the factors (fandisk, beetle).
const MAX_CG_ITERATIONS: usize = 8;

/// Solves the SPD systems of one Newton run, reusing the symbolic analysis
/// and, while the metric changes little, the factorization itself.
///
/// Near the solution a Newton step changes u by little, so the factors of an
/// earlier Hessian are an excellent preconditioner for the current one, and
/// conjugate gradients with it converge in a few iterations at the cost of a
/// few triangular solves. This is an inexact Newton method (Dembo,
/// Eisenstat, Steihaug 1982): with the linear residual at most
/// η·‖g‖, η ≤ ‖g‖∞, the quadratic convergence of Newton's method is kept.
/// When CG does not reach η within [`MAX_CG_ITERATIONS`] the matrix is
/// factored afresh (symbolic analysis only when the pattern changed).
#[derive(Default)]
pub(crate) struct NewtonSolver {
    factorization: Option<Ldlt>,
    /// How many symbolic analyses were made (1 when the pattern never changed).
    pub(crate) analyses: usize,
    /// How many numeric factorizations were made.
    pub(crate) factorizations: usize,
    /// Systems solved by preconditioned CG with earlier factors.
    pub(crate) preconditioned_solves: usize,
    /// CG iterations over all attempts (including those that fell back).
    pub(crate) cg_iterations: usize,
}

impl NewtonSolver {
    pub(crate) fn new() -> Self {
        NewtonSolver::default()
    }

    /// Solves `matrix · x = rhs` to relative residual `eta` (‖rhs − Ax‖₂ ≤
    /// eta·‖rhs‖₂; a fresh factorization solves it to rounding).
    /// `pattern_changed` says whether flips changed the connectivity since
    /// the previous call; when it did not, a refactorization skips the
    /// symbolic analysis.
    ///
    /// # Errors
    /// [`Error::Linear`] when the matrix is not numerically positive definite
    /// (degenerate metric) or not finite.
    pub(crate) fn solve(&mut self, matrix: &CsMat<f64>, rhs: &[f64], pattern_changed: bool, eta: f64) -> Result<Vec<f64>, Error> {
        if let Some(ldlt) = self.factorization.as_ref().filter(|l| l.dim() == rhs.len()) {
            let (x, iterations) = preconditioned_cg(matrix, rhs, ldlt, eta);
            self.cg_iterations += iterations;
            if let Some(x) = x {
                self.preconditioned_solves += 1;
                return Ok(x);
            }
        }
        let reused = match self.factorization.as_mut() {
            Some(ldlt) if !pattern_changed && ldlt.symbolic().matches_pattern(matrix) => {
                ldlt.refactor(matrix)?;
                true
            }
            _ => false,
        };
        if !reused {
            self.factorization = Some(Ldlt::factor(matrix, PivotCheck::PositiveDefinite)?);
            self.analyses += 1;
        }
        self.factorizations += 1;
        let ldlt = self.factorization.as_ref().expect("factored above");
        Ok(ldlt.try_solve(rhs)?)
    }
}


/// Conjugate gradients on `a x = b` from x = 0, preconditioned by the
/// factors `m` of a nearby SPD matrix. Returns the solution once
/// ‖b − a x‖₂ ≤ eta·‖b‖₂, or None after [`MAX_CG_ITERATIONS`] (or a
/// breakdown), with the iterations spent.
fn preconditioned_cg(a: &CsMat<f64>, b: &[f64], m: &Ldlt, eta: f64) -> (Option<Vec<f64>>, usize) {
    let n = b.len();
    let b_norm = dot(b, b).sqrt();
    let target = eta * b_norm;
    let mut x = vec![0.0; n];
    let mut r = b.to_vec();
    let mut z = r.clone();
    if m.try_solve_in_place(&mut z).is_err() {
        return (None, 0);
    }
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    for iteration in 1..=MAX_CG_ITERATIONS {
        symmetric_multiply(a, &p, &mut ap);
        let pap = dot(&p, &ap);
        if !(pap > 0.0 && rz > 0.0) {
            return (None, iteration);
        }
        let alpha = rz / pap;
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        let norm = dot(&r, &r).sqrt();
        if norm <= target {
            return (Some(x), iteration);
        }
        // Give up early when the rate so far, extrapolated geometrically,
        // would not reach the target within the budget either.
        if iteration >= 3 && (norm / b_norm).powf(MAX_CG_ITERATIONS as f64 / iteration as f64) > eta {
            return (None, iteration);
        }
        z.copy_from_slice(&r);
        if m.try_solve_in_place(&mut z).is_err() {
            return (None, iteration);
        }
        let rz_next = dot(&r, &z);
        let beta = rz_next / rz;
        rz = rz_next;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
    (None, MAX_CG_ITERATIONS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sparse::TriMat;

    /// A 1D Laplacian plus `shift`·I, full symmetric storage.
    fn path_laplacian(n: usize, shift: f64) -> CsMat<f64> {
        let mut t = TriMat::new((n, n));
        for i in 0..n {
            t.add_triplet(i, i, 2.0 + shift);
            if i + 1 < n {
                t.add_triplet(i, i + 1, -1.0);
                t.add_triplet(i + 1, i, -1.0);
            }
        }
        t.to_csc()
    }

    #[test]
    fn stale_factors_precondition_a_nearby_matrix_and_a_far_one_is_factored() {
        let n = 50;
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut solver = NewtonSolver::new();
        let first = path_laplacian(n, 0.1);
        solver.solve(&first, &b, true, 1e-12).unwrap();
        assert_eq!((solver.factorizations, solver.preconditioned_solves), (1, 0));
        // A small change of the values: CG with the old factors suffices.
        let near = path_laplacian(n, 0.1001);
        let x = solver.solve(&near, &b, false, 1e-10).unwrap();
        assert_eq!((solver.factorizations, solver.preconditioned_solves), (1, 1));
        let mut ax = vec![0.0; n];
        symmetric_multiply(&near, &x, &mut ax);
        let residual: f64 = ax.iter().zip(&b).map(|(p, q)| (p - q).powi(2)).sum::<f64>().sqrt();
        assert!(residual <= 1e-10 * dot(&b, &b).sqrt(), "{residual:e}");
        // A large change: CG gives up and the matrix is refactored on the same pattern.
        let far = path_laplacian(n, 3.0);
        solver.solve(&far, &b, false, 1e-12).unwrap();
        assert_eq!((solver.factorizations, solver.analyses, solver.preconditioned_solves), (2, 1, 1));
    }
}

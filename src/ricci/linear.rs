//! The Newton system H δu = −g with H the gauge-reduced cotangent Laplacian,
//! solved by the crate's sparse LDLᵀ. The symbolic analysis (AMD ordering,
//! elimination tree, structure of L) depends only on the triangulation's
//! connectivity, so it is kept while no flip changes the pattern and only the
//! numeric factorization is redone. For the same reason the matrix is
//! assembled straight into a CSC pattern built once per connectivity
//! ([`HessianPattern`]) instead of sorting triplets every iteration.

use crate::error::Error;
use crate::mesh::{EdgeData, HalfedgeMesh, VertexData, VertexId};
use crate::sparse::{CsMat, Ldlt, PivotCheck};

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

/// Solves the SPD systems of one Newton run, reusing the symbolic analysis.
#[derive(Default)]
pub(crate) struct NewtonSolver {
    factorization: Option<Ldlt>,
    /// How many symbolic analyses were made (1 when the pattern never changed).
    pub(crate) analyses: usize,
}

impl NewtonSolver {
    pub(crate) fn new() -> Self {
        NewtonSolver::default()
    }

    /// Solves `matrix · x = rhs`. `pattern_changed` says whether flips changed
    /// the connectivity since the previous call; when it did not, only the
    /// numeric factorization is redone.
    ///
    /// # Errors
    /// [`Error::Linear`] when the matrix is not numerically positive definite
    /// (degenerate metric) or not finite.
    pub(crate) fn solve(&mut self, matrix: &CsMat<f64>, rhs: &[f64], pattern_changed: bool) -> Result<Vec<f64>, Error> {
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
        let ldlt = self.factorization.as_ref().expect("factored above");
        Ok(ldlt.try_solve(rhs)?)
    }
}

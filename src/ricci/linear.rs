//! The Newton system H δu = −g with H the gauge-reduced cotangent Laplacian,
//! solved by the crate's sparse LDLᵀ. The symbolic analysis (AMD ordering,
//! elimination tree, structure of L) depends only on the triangulation's
//! connectivity, so it is kept while no flip changes the pattern and only the
//! numeric factorization is redone.

use crate::error::Error;
use crate::sparse::{CsMat, Ldlt, PivotCheck};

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

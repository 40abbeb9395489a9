//! The Newton system H δu = −g with H the (gauge-reduced) cotangent Laplacian.
//!
//! TEMPORARY: a Jacobi-preconditioned conjugate gradient stands in until the
//! crate's sparse LDLᵀ lands; it will be replaced by `sparse::Ldlt` with the
//! symbolic analysis reused while no flip changed the pattern.

use crate::error::Error;
use crate::sparse::CsMat;

/// Solves the SPD systems of one Newton run.
#[derive(Debug, Default)]
pub(crate) struct NewtonSolver {}

impl NewtonSolver {
    pub(crate) fn new() -> Self {
        NewtonSolver {}
    }

    /// Solves `matrix · x = rhs`. `pattern_changed` says whether flips changed
    /// the sparsity pattern since the previous call (then the symbolic
    /// factorization must be redone).
    ///
    /// # Errors
    /// [`Error::NotConverged`] when the solve fails.
    pub(crate) fn solve(&mut self, matrix: &CsMat<f64>, rhs: &[f64], _pattern_changed: bool) -> Result<Vec<f64>, Error> {
        conjugate_gradient(matrix, rhs)
    }
}

/// TEMPORARY Jacobi-preconditioned CG to relative residual 1e-13.
fn conjugate_gradient(matrix: &CsMat<f64>, rhs: &[f64]) -> Result<Vec<f64>, Error> {
    let n = rhs.len();
    let multiply = |x: &[f64], y: &mut [f64]| {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (j, column) in matrix.outer_iterator().enumerate() {
            for (i, &a) in column.iter() {
                y[i] += a * x[j];
            }
        }
    };
    let mut diagonal = vec![1.0; n];
    for (j, column) in matrix.outer_iterator().enumerate() {
        for (i, &a) in column.iter() {
            if i == j && a > 0.0 {
                diagonal[i] = a;
            }
        }
    }
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let b_norm = norm(rhs);
    let mut x = vec![0.0; n];
    if b_norm == 0.0 {
        return Ok(x);
    }
    let mut r = rhs.to_vec();
    let mut z: Vec<f64> = r.iter().zip(&diagonal).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let mut q = vec![0.0; n];
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    for _ in 0..20 * n + 100 {
        multiply(&p, &mut q);
        let pq: f64 = p.iter().zip(&q).map(|(a, b)| a * b).sum();
        if !(pq > 0.0) {
            break;
        }
        let alpha = rz / pq;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        if norm(&r) <= 1e-13 * b_norm {
            return Ok(x);
        }
        for i in 0..n {
            z[i] = r[i] / diagonal[i];
        }
        let rz_next: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_next / rz;
        rz = rz_next;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    let residual = norm(&r) / b_norm;
    if residual < 1e-8 {
        return Ok(x);
    }
    Err(Error::NotConverged { stage: "ricci flow (linear solve)", iterations: 0, residual })
}

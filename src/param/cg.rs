//! Jacobi-preconditioned conjugate gradients on a sparse SPD matrix, with a
//! record of the residual per iteration and the time it was reached: the
//! paper's Fig. 9 compares this convergence from the Ricci-flow immersion
//! and from zero.

use crate::sparse::{dot, symmetric_multiply, CsMat};
use serde::Serialize;
use crate::clock::Stopwatch;

/// The convergence record of one CG run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CgTrace {
    /// Iterations done.
    pub iterations: usize,
    /// True when the relative residual fell below the tolerance.
    pub converged: bool,
    /// `‖b − A x_i‖ / ‖b‖` after iteration `i` (entry 0: the starting value).
    pub residuals: Vec<f64>,
    /// Milliseconds since the start when each residual was reached.
    pub times_ms: Vec<f64>,
}

impl CgTrace {
    /// The first iteration whose relative residual is below `tolerance`.
    pub fn iterations_to(&self, tolerance: f64) -> Option<usize> {
        self.residuals.iter().position(|&r| r < tolerance)
    }
}

/// Solves `A x = b` from `x` (the starting value, overwritten with the
/// result) until `‖r‖ ≤ tolerance·‖b‖` or `max_iterations`.
pub fn conjugate_gradient(a: &CsMat<f64>, b: &[f64], x: &mut [f64], tolerance: f64, max_iterations: usize) -> CgTrace {
    let start = Stopwatch::start();
    let n = b.len();
    let mut diagonal = vec![1.0; n];
    for (j, col) in a.outer_iterator().enumerate() {
        if let Some(&d) = col.get(j) {
            if d > 0.0 {
                diagonal[j] = d;
            }
        }
    }
    let b_norm = dot(b, b).sqrt().max(f64::MIN_POSITIVE);
    let mut r = vec![0.0; n];
    symmetric_multiply(a, x, &mut r);
    for i in 0..n {
        r[i] = b[i] - r[i];
    }
    let mut z: Vec<f64> = r.iter().zip(&diagonal).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    let mut trace = CgTrace { residuals: vec![dot(&r, &r).sqrt() / b_norm], times_ms: vec![0.0], ..CgTrace::default() };
    while trace.iterations < max_iterations {
        if *trace.residuals.last().expect("non-empty") <= tolerance {
            trace.converged = true;
            break;
        }
        symmetric_multiply(a, &p, &mut ap);
        let pap = dot(&p, &ap);
        if pap <= 0.0 || !pap.is_finite() {
            break;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        for i in 0..n {
            z[i] = r[i] / diagonal[i];
        }
        let rz_next = dot(&r, &z);
        let beta = rz_next / rz;
        rz = rz_next;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
        trace.iterations += 1;
        trace.residuals.push(dot(&r, &r).sqrt() / b_norm);
        trace.times_ms.push(start.elapsed_ms());
    }
    if !trace.converged && *trace.residuals.last().expect("non-empty") <= tolerance {
        trace.converged = true;
    }
    trace
}

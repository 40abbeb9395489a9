//! Greedy rounding of the integer variables (Bommes, Zimmer, Kobbelt 2009,
//! "Mixed-integer quadrangulation", §4) by sequential conditioning.
//!
//! The reduced energy is `E(y) = ½ yᵀ K y − rᵀ y` with minimizer `y*`.
//! Fixing a set `S` of variables to values `c` moves the minimizer to
//! `y* + K⁻¹ E_Sᵀ (C_SS)⁻¹ (c − y*_S)` with `C = E K⁻¹ Eᵀ` restricted to the
//! integer variables, and raises the energy by `½ δᵀ C_SS⁻¹ δ`. Fixing one
//! variable `j` at a time is a rank-one update of `C` (the Schur complement,
//! as in conditioning a Gaussian), so the whole greedy loop needs one
//! factorization of `K` and one solve per integer variable — instead of a
//! new elimination, assembly and factorization after every batch.
//!
//! Order: at each step the pending variable whose rounding raises the
//! energy least, `δ_j² / C_jj` (the brief of MIQ §4, "round the variables
//! with the least impact first"), with the value of every other integer
//! variable updated after each step exactly as a re-solve would.

use crate::error::Error;

/// Rounds the integer columns greedily. `y_int[k]` is the current value of
/// column `k`, `solve(e)` returns `K⁻¹ e`. Returns the rounded value of
/// every integer column, in the given order of `columns`.
///
/// # Errors
/// What `solve` reports.
pub fn round_by_conditioning(
    columns: &[usize],
    y_int: &[f64],
    mut solve: impl FnMut(&[f64]) -> Result<Vec<f64>, Error>,
    dim: usize,
) -> Result<Vec<f64>, Error> {
    let m = columns.len();
    // C[i*m + k] = (K⁻¹)_{columns[i], columns[k]}: an m × m matrix over the integer variables only.
    let mut c = vec![0.0; m * m];
    let mut unit = vec![0.0; dim];
    for (k, &col) in columns.iter().enumerate() {
        unit[col] = 1.0;
        let z = solve(&unit)?;
        unit[col] = 0.0;
        for (i, &row) in columns.iter().enumerate() {
            c[i * m + k] = z[row];
        }
    }
    let scale = (0..m).map(|i| c[i * m + i].abs()).fold(0.0, f64::max);
    let mut x = y_int.to_vec();
    let mut done = vec![false; m];
    for _ in 0..m {
        let cost = |j: usize| {
            let d = x[j] - x[j].round();
            d * d / c[j * m + j].max(1e-300)
        };
        let Some(j) = (0..m).filter(|&j| !done[j]).min_by(|&a, &b| cost(a).total_cmp(&cost(b))) else { break };
        done[j] = true;
        let delta = x[j].round() - x[j];
        let cjj = c[j * m + j];
        x[j] = x[j].round();
        // No freedom left (fixed by earlier roundings, hence already integer): nothing to propagate.
        if cjj <= 1e-12 * scale {
            continue;
        }
        let column: Vec<f64> = (0..m).map(|i| c[i * m + j]).collect();
        for i in 0..m {
            if done[i] {
                continue;
            }
            x[i] += column[i] * delta / cjj;
            let ci = column[i] / cjj;
            for k in 0..m {
                c[i * m + k] -= ci * column[k];
            }
        }
        for k in 0..m {
            c[j * m + k] = 0.0;
        }
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// K = [[2, −1], [−1, 2]] on two integer variables with minimizer
    /// (0.4, 0.9): rounding the cheaper one (0.9 → 1) moves the other by
    /// the conditional mean to 0.4 + 0.5·0.1 = 0.45, which rounds to 0.
    #[test]
    fn conditioning_updates_the_pending_values() {
        let inv = [[2.0 / 3.0, 1.0 / 3.0], [1.0 / 3.0, 2.0 / 3.0]];
        let solve = |e: &[f64]| Ok((0..2).map(|i| inv[i][0] * e[0] + inv[i][1] * e[1]).collect());
        let x = round_by_conditioning(&[0, 1], &[0.4, 0.9], solve, 2).unwrap();
        assert_eq!(x, vec![0.0, 1.0]);
    }

    /// Strong coupling: y = (0.45, 0.45) with K⁻¹ nearly singular along
    /// (1, 1) means both move together; after rounding the first to 0 the
    /// second follows to about 0 instead of rounding independently.
    #[test]
    fn coupled_variables_round_together() {
        let inv = [[1.0, 0.99], [0.99, 1.0]];
        let solve = |e: &[f64]| Ok((0..2).map(|i| inv[i][0] * e[0] + inv[i][1] * e[1]).collect());
        let x = round_by_conditioning(&[0, 1], &[0.55, 0.45], solve, 2).unwrap();
        assert_eq!(x[0], x[1]);
    }
}

//! Greedy rounding of the integer variables (Bommes, Zimmer, Kobbelt 2009,
//! "Mixed-integer quadrangulation", §4) by sequential conditioning.
//!
//! The reduced energy is `E(y) = ½ yᵀ K y − rᵀ y` with minimizer `y*`.
//! Fixing a set `S` of variables to values `c` moves the minimizer to
//! `y* + K⁻¹ E_Sᵀ (C_SS)⁻¹ (c − y*_S)` with `C = E K⁻¹ Eᵀ` restricted to the
//! integer variables, and raises the energy by `½ δᵀ C_SS⁻¹ δ`. Fixing one
//! variable `j` at a time is a rank-one update of `C` (the Schur complement,
//! as in conditioning a Gaussian), so the whole greedy loop needs one
//! factorization of `K` and one solve per integer variable (done 16 at a
//! time, reading `L` once for each block) — instead of a new elimination,
//! assembly and factorization after every batch.
//!
//! Order: at each step the pending variable whose rounding raises the
//! energy least, `δ_j² / C_jj` (the brief of MIQ §4, "round the variables
//! with the least impact first"), with the value of every other integer
//! variable updated after each step exactly as a re-solve would.

use super::constraints::Affine;
use super::poisson::FaceTerms;
use crate::error::Error;

/// Rounding outcomes that would collapse a face whatever the real variables
/// do: two corners of one face on the same grid point (two adjacent cones),
/// or all three corners of a face on the same integer iso-line (a cone
/// beside a feature curve, two parallel feature curves one face apart).
/// A rounding that completes such a coincidence is turned the other way
/// (to the second-nearest integer), which keeps the two apart by one cell —
/// the quad mesh then has a row of quads where the continuous map had
/// less than half a cell (cf. the "collapse" failures that Campen, Bommes,
/// Kobbelt 2015 prevent by quantizing the motorcycle graph).
#[derive(Debug, Default)]
pub struct CollisionGuard {
    /// Each watch: points (one or two coordinates each, as affine
    /// expressions over integer columns) that must not all coincide.
    watches: Vec<Vec<Vec<Expr>>>,
    /// Per integer column (index into the `columns` slice): the watches using it.
    by_column: Vec<Vec<u32>>,
}

/// Rings around an integer point within which another integer point must not coincide with it.
const POINT_RINGS: u32 = 3;
/// Rings around an integer point within which an integer iso-line must not pass through it.
const ISO_RINGS: u32 = 2;

/// `Σ a·x[k] + constant` over integer-column positions `k`.
#[derive(Clone, Debug, PartialEq)]
struct Expr {
    terms: Vec<(u32, f64)>,
    constant: f64,
}

impl Expr {
    fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(k, a)| a * x[k as usize]).sum::<f64>()
    }
}

impl CollisionGuard {
    /// Finds the watches of every face. `expressions` are the cut-vertex
    /// coordinates in free variables, `position[v]` the index of free integer
    /// variable `v` among the rounded columns (`u32::MAX` for real or
    /// dependent variables), `values` the continuous solution by variable.
    pub fn new(terms: &FaceTerms, expressions: &[Affine], position: &[u32], values: &[f64]) -> Self {
        let integer_only = |e: &Affine| -> Option<Expr> {
            let mut terms = Vec::with_capacity(e.terms.len());
            for &(v, a) in &e.terms {
                match position[v as usize] {
                    u32::MAX => return None,
                    k => terms.push((k, a)),
                }
            }
            Some(Expr { terms, constant: e.constant })
        };
        let mut guard = CollisionGuard::default();
        let cut_vertices = expressions.len() / 2;
        let coords: Vec<[Option<Expr>; 2]> =
            (0..cut_vertices).map(|cv| [0, 1].map(|c| integer_only(&expressions[2 * cv + c]))).collect();
        let value = |cv: u32, c: usize| expressions[2 * cv as usize + c].eval(values);
        // Faces of every cut vertex (the disk's connectivity: one chart).
        let corners = terms.corners.as_slice();
        let mut faces_of: Vec<Vec<u32>> = vec![Vec::new(); cut_vertices];
        for (f, face) in corners.iter().enumerate() {
            for &cv in face {
                faces_of[cv as usize].push(f as u32);
            }
        }
        // Three corners of one face on one integer iso-line.
        for face in corners {
            for c in 0..2 {
                if let [Some(a), Some(b), Some(d)] = face.map(|cv| coords[cv as usize][c].as_ref()) {
                    let points = vec![vec![a.clone()], vec![b.clone()], vec![d.clone()]];
                    guard.add(points, face.iter().map(|&cv| vec![value(cv, c)]).collect());
                }
            }
        }
        // Around every integer point (a cone, a feature corner): other
        // integer points within POINT_RINGS rings must not coincide with it,
        // and integer iso-line edges within ISO_RINGS rings must not pass through it.
        let mut depth = vec![u32::MAX; cut_vertices];
        let mut seen_edges = std::collections::HashSet::new();
        for p in 0..cut_vertices as u32 {
            let [Some(pu), Some(pv)] = &coords[p as usize] else { continue };
            let mut reached = vec![p];
            depth[p as usize] = 0;
            let mut frontier = vec![p];
            for ring in 1..=POINT_RINGS {
                let mut next = Vec::new();
                for &a in &frontier {
                    for &f in &faces_of[a as usize] {
                        for &b in &corners[f as usize] {
                            if depth[b as usize] == u32::MAX {
                                depth[b as usize] = ring;
                                next.push(b);
                            }
                        }
                    }
                }
                reached.extend_from_slice(&next);
                frontier = next;
            }
            for &q in &reached {
                if q > p {
                    if let [Some(qu), Some(qv)] = &coords[q as usize] {
                        let points = vec![vec![pu.clone(), pv.clone()], vec![qu.clone(), qv.clone()]];
                        let continuous = [p, q].iter().map(|&cv| vec![value(cv, 0), value(cv, 1)]).collect();
                        guard.add(points, continuous);
                    }
                }
                if depth[q as usize] >= ISO_RINGS {
                    continue;
                }
                for &f in &faces_of[q as usize] {
                    let face = corners[f as usize];
                    for (a, b) in [(face[0], face[1]), (face[1], face[2]), (face[2], face[0])] {
                        for c in 0..2 {
                            let (Some(ac), Some(bc)) = (&coords[a as usize][c], &coords[b as usize][c]) else { continue };
                            if a == p || b == p || !seen_edges.insert((p, a.min(b), a.max(b), c)) {
                                continue;
                            }
                            let pc = if c == 0 { pu } else { pv };
                            let points = vec![vec![pc.clone()], vec![ac.clone()], vec![bc.clone()]];
                            guard.add(points, [p, a, b].iter().map(|&cv| vec![value(cv, c)]).collect());
                        }
                    }
                }
            }
            for &q in &reached {
                depth[q as usize] = u32::MAX;
            }
        }
        guard
    }

    /// Watches `points` unless they already coincide in the continuous map
    /// (the same variables by construction: rounding cannot separate them).
    fn add(&mut self, points: Vec<Vec<Expr>>, continuous: Vec<Vec<f64>>) {
        if continuous.windows(2).all(|w| w[0].iter().zip(&w[1]).all(|(a, b)| (a - b).abs() < 1e-9)) {
            return;
        }
        let id = self.watches.len() as u32;
        let mut used: Vec<u32> = points.iter().flatten().flat_map(|e| e.terms.iter().map(|t| t.0)).collect();
        used.sort_unstable();
        used.dedup();
        for k in used {
            let k = k as usize;
            if self.by_column.len() <= k {
                self.by_column.resize(k + 1, Vec::new());
            }
            self.by_column[k].push(id);
        }
        self.watches.push(points);
    }

    /// True when setting column `k` (already written into `x`) completes a
    /// coincidence: every column of some watch of `k` is rounded and its points agree.
    fn collides(&self, k: usize, x: &[f64], done: &[bool]) -> bool {
        let Some(ids) = self.by_column.get(k) else { return false };
        ids.iter().any(|&id| {
            let points = &self.watches[id as usize];
            let ready = points.iter().flatten().all(|e| e.terms.iter().all(|&(c, _)| c as usize == k || done[c as usize]));
            ready
                && points.windows(2).all(|w| w[0].iter().zip(&w[1]).all(|(a, b)| (a.eval(x) - b.eval(x)).abs() < 1e-9))
        })
    }

    /// Number of watches (for diagnostics).
    pub fn len(&self) -> usize {
        self.watches.len()
    }

    /// True when nothing is watched.
    pub fn is_empty(&self) -> bool {
        self.watches.is_empty()
    }
}

/// Right-hand sides per call of `solve_many` in [`round_by_conditioning`]:
/// enough to read `L` once for many columns, few enough that the block
/// (`dim × 16` numbers) stays small next to the factorization.
const SOLVE_BLOCK: usize = 16;

/// Rounds the integer columns greedily. `y_int[k]` is the current value of
/// column `k`, `solve_many(b, count)` overwrites the `count` column-major
/// right-hand sides `b` (each of length `dim`) with `K⁻¹ b`; a rounding that `guard` reports
/// as a collision goes to the second-nearest integer instead. Returns the
/// rounded value of every integer column, in the given order of `columns`.
///
/// # Errors
/// What `solve` reports.
pub fn round_by_conditioning(
    columns: &[usize],
    y_int: &[f64],
    mut solve_many: impl FnMut(&mut [f64], usize) -> Result<(), Error>,
    dim: usize,
    guard: &CollisionGuard,
) -> Result<Vec<f64>, Error> {
    let m = columns.len();
    // C[i*m + k] = (K⁻¹)_{columns[i], columns[k]}: an m × m matrix over the integer variables only.
    let mut c = vec![0.0; m * m];
    let mut block = vec![0.0; dim * SOLVE_BLOCK.min(m)];
    for (first, chunk) in (0..m).step_by(SOLVE_BLOCK).zip(columns.chunks(SOLVE_BLOCK)) {
        let block = &mut block[..dim * chunk.len()];
        block.fill(0.0);
        for (b, &col) in chunk.iter().enumerate() {
            block[b * dim + col] = 1.0;
        }
        solve_many(block, chunk.len())?;
        for b in 0..chunk.len() {
            let z = &block[b * dim..(b + 1) * dim];
            for (i, &row) in columns.iter().enumerate() {
                c[i * m + first + b] = z[row];
            }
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
        let continuous = x[j];
        x[j] = continuous.round();
        if guard.collides(j, &x, &done) {
            let away = if continuous >= x[j] { x[j] + 1.0 } else { x[j] - 1.0 };
            let nearest = x[j];
            x[j] = away;
            if guard.collides(j, &x, &done) {
                x[j] = nearest;
            }
        }
        done[j] = true;
        let delta = x[j] - continuous;
        let cjj = c[j * m + j];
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

    /// `solve_many` for a 2 × 2 `K` given by its inverse.
    fn times(inv: [[f64; 2]; 2]) -> impl FnMut(&mut [f64], usize) -> Result<(), Error> {
        move |b: &mut [f64], count: usize| {
            for e in b.chunks_exact_mut(2).take(count) {
                let (x, y) = (e[0], e[1]);
                e[0] = inv[0][0] * x + inv[0][1] * y;
                e[1] = inv[1][0] * x + inv[1][1] * y;
            }
            Ok(())
        }
    }

    /// K = [[2, −1], [−1, 2]] on two integer variables with minimizer
    /// (0.4, 0.9): rounding the cheaper one (0.9 → 1) moves the other by
    /// the conditional mean to 0.4 + 0.5·0.1 = 0.45, which rounds to 0.
    #[test]
    fn conditioning_updates_the_pending_values() {
        let inv = [[2.0 / 3.0, 1.0 / 3.0], [1.0 / 3.0, 2.0 / 3.0]];
        let x = round_by_conditioning(&[0, 1], &[0.4, 0.9], times(inv), 2, &CollisionGuard::default()).unwrap();
        assert_eq!(x, vec![0.0, 1.0]);
    }

    /// Strong coupling: y = (0.45, 0.45) with K⁻¹ nearly singular along
    /// (1, 1) means both move together; after rounding the first to 0 the
    /// second follows to about 0 instead of rounding independently.
    #[test]
    fn coupled_variables_round_together() {
        let inv = [[1.0, 0.99], [0.99, 1.0]];
        let x = round_by_conditioning(&[0, 1], &[0.55, 0.45], times(inv), 2, &CollisionGuard::default()).unwrap();
        assert_eq!(x[0], x[1]);
    }
}

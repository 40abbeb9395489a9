//! Local fold removal after quantization: Gauss–Seidel moves of single
//! vertices inside their one-ring's kernel (the "reprojection" alternative
//! to MIQ's stiffening, Bommes, Zimmer, Kobbelt 2009 §5).
//!
//! After rounding, every remaining free variable is real, and the free
//! variables that only one input vertex's corners depend on (its two
//! coordinates; one along an iso-line on a feature; none at a cone) can be
//! changed without touching any constraint: seams, cones and iso-lines stay
//! exact because they were eliminated, not penalized.
//!
//! Moving one vertex `w` by its free variables `z` (dimension 1 or 2) leaves
//! every other corner fixed, so the signed area of every face around `w` is
//! *affine* in `z`: the set of positions where the one-ring is unfolded is
//! a convex polygon (the kernel), found exactly by the max–min linear
//! program `max_z min_f det_f(z)/ref_f` (solved by enumerating its vertices;
//! a ring has ≲ 20 faces). The new position is the point of the segment
//! from that centre towards the local energy minimum that keeps every face
//! at least `ε` of its target area, so unfolded rings also stay close to the
//! Poisson solution.

use super::constraints::Affine;
use super::poisson::FaceTerms;
use crate::cut::CutMesh;
use super::winds_once;
use crate::mesh::{FaceData, FaceId, HalfedgeData, SurfaceMesh, VertexData, VertexId};

/// Minimum signed area of a face, relative to its target area, that a move must keep.
const MIN_RELATIVE_AREA: f64 = 0.1;

/// What [`untangle`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UntangleStats {
    /// Gauss–Seidel sweeps.
    pub sweeps: usize,
    /// Single-vertex moves.
    pub moves: usize,
}

/// The problem: the free variables' values (by variable index), the
/// expressions of every cut-vertex coordinate, and the energy terms.
pub struct Untangler<'a> {
    mesh: &'a SurfaceMesh,
    terms: &'a FaceTerms,
    weights: &'a FaceData<f64>,
    expressions: &'a [Affine],
    /// Per input vertex: the free variables only its corners depend on.
    local: VertexData<Vec<u32>>,
    /// Per face: its target uv area (twice, like the signed areas).
    reference: FaceData<f64>,
    /// Per vertex: its cone index in quarter turns (its one-ring must keep
    /// the uv angle 2π minus that many quarter turns).
    cone_index: &'a VertexData<i32>,
    /// Per corner (halfedge): its cut-mesh vertex.
    corner_vertex: &'a HalfedgeData<u32>,
    /// Per cut-mesh vertex: the input vertex it came from.
    origin: &'a [VertexId],
}

impl<'a> Untangler<'a> {
    /// Finds the movable variables of every vertex.
    pub fn new(
        mesh: &'a SurfaceMesh,
        cut: &'a CutMesh,
        terms: &'a FaceTerms,
        weights: &'a FaceData<f64>,
        expressions: &'a [Affine],
        variable_count: usize,
        cone_index: &'a VertexData<i32>,
    ) -> Self {
        // owner[v]: the one input vertex whose corners use free variable v, or MANY.
        const NONE: u32 = u32::MAX;
        const MANY: u32 = u32::MAX - 1;
        let mut owner = vec![NONE; variable_count];
        for (row, e) in expressions.iter().enumerate() {
            let w = cut.origin[row / 2].0;
            for &(v, _) in &e.terms {
                let o = &mut owner[v as usize];
                *o = if *o == NONE || *o == w { w } else { MANY };
            }
        }
        let mut local = VertexData::filled(mesh.vertex_count(), Vec::new());
        for (v, &o) in owner.iter().enumerate() {
            if o != NONE && o != MANY {
                local[VertexId(o)].push(v as u32);
            }
        }
        let reference = FaceData::from_vec(
            mesh.faces()
                .map(|f| {
                    let t = terms.targets[f];
                    2.0 * terms.areas[f] * (t[0][0] * t[1][1] - t[0][1] * t[1][0]).abs()
                })
                .collect(),
        );
        Untangler { mesh, terms, weights, expressions, local, reference, cone_index, corner_vertex: &cut.corner_vertex, origin: &cut.origin }
    }

    fn uv(&self, cv: u32, values: &[f64]) -> [f64; 2] {
        let r = 2 * cv as usize;
        [self.expressions[r].eval(values), self.expressions[r + 1].eval(values)]
    }

    /// The uv of cut vertex `cv` while `moving` is being moved: evaluated
    /// for the corners of `moving`, read from `cache` (every cut vertex's uv
    /// as last evaluated) for all others, which no move of `moving` changes
    /// since the variables it moves are its own. An expression can hold
    /// many terms (a cut vertex far along a chain of seams), so evaluating
    /// each corner of every face anew on every sweep is what the cache saves.
    fn corner_uv(&self, cv: u32, moving: VertexId, cache: &[[f64; 2]], values: &[f64]) -> [f64; 2] {
        if self.origin[cv as usize] == moving {
            self.uv(cv, values)
        } else {
            cache[cv as usize]
        }
    }

    /// Twice the signed uv area of `f`.
    pub fn signed_area(&self, f: FaceId, values: &[f64]) -> f64 {
        self.signed_area_of(f, |cv| self.uv(cv, values))
    }

    /// Twice the signed area of `f` with its corners' uv from `uv`.
    fn signed_area_of(&self, f: FaceId, uv: impl Fn(u32) -> [f64; 2]) -> f64 {
        let p = self.terms.corners[f].map(uv);
        (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0])
    }

    /// The Poisson energy of face `f` (as in [`super::poisson::assemble`]) with its corners' uv from `uv`.
    fn face_energy(&self, f: FaceId, uv: impl Fn(u32) -> [f64; 2]) -> f64 {
        let p = self.terms.corners[f].map(uv);
        let g = self.terms.gradients[f];
        let mut e = 0.0;
        for c in 0..2 {
            let target = self.terms.targets[f][c];
            let grad = [0, 1].map(|k| (0..3).map(|i| p[i][c] * g[i][k]).sum::<f64>() - target[k]);
            e += grad[0] * grad[0] + grad[1] * grad[1];
        }
        self.weights[f] * self.terms.areas[f] * e
    }

    fn ring(&self, w: VertexId) -> Vec<FaceId> {
        self.mesh.outgoing(w).filter_map(|h| self.mesh.face(h)).collect()
    }

    /// Moves vertex `w` (see the module docs), the uv of every other corner
    /// read from `cache`. Returns true when it moved.
    fn relax(&self, w: VertexId, values: &mut [f64], cache: &[[f64; 2]]) -> bool {
        let vars = &self.local[w];
        if vars.is_empty() || vars.len() > 2 {
            return false;
        }
        let d = vars.len();
        let ring = self.ring(w);
        let z0: Vec<f64> = vars.iter().map(|&v| values[v as usize]).collect();
        let set = |values: &mut [f64], z: &[f64]| {
            for (k, &v) in vars.iter().enumerate() {
                values[v as usize] = z[k];
            }
        };
        // Affine areas a·z + b, normalized by the face's reference area.
        let mut lines = Vec::with_capacity(ring.len());
        for &f in &ring {
            let r = self.reference[f].max(1e-300);
            set(values, &z0);
            let b = self.signed_area_of(f, |cv| self.corner_uv(cv, w, cache, values)) / r;
            let mut a = [0.0; 2];
            for k in 0..d {
                let mut z = z0.clone();
                z[k] += 1.0;
                set(values, &z);
                a[k] = self.signed_area_of(f, |cv| self.corner_uv(cv, w, cache, values)) / r - b;
            }
            lines.push((a, b));
        }
        // The local quadratic energy from values at z0 ± e_k and z0 + e_0 + e_1 (exact for quadratics).
        let energy = |values: &mut [f64], z: &[f64]| {
            set(values, z);
            ring.iter().map(|&f| self.face_energy(f, |cv| self.corner_uv(cv, w, cache, values))).sum::<f64>()
        };
        let e0 = energy(values, &z0);
        let mut grad = [0.0; 2];
        let mut hess = [[0.0; 2]; 2];
        for k in 0..d {
            let mut zp = z0.clone();
            zp[k] += 1.0;
            let mut zm = z0.clone();
            zm[k] -= 1.0;
            let (ep, em) = (energy(values, &zp), energy(values, &zm));
            grad[k] = 0.5 * (ep - em);
            hess[k][k] = ep + em - 2.0 * e0;
        }
        if d == 2 {
            let e11 = energy(values, &[z0[0] + 1.0, z0[1] + 1.0]);
            hess[0][1] = e11 - e0 - grad[0] - grad[1] - 0.5 * (hess[0][0] + hess[1][1]);
            hess[1][0] = hess[0][1];
        }
        let step = newton_step(d, grad, hess);
        let z_opt: Vec<f64> = (0..d).map(|k| z0[k] + step[k]).collect();
        let worst = |z: &[f64]| lines.iter().map(|(a, b)| b + (0..d).map(|k| a[k] * (z[k] - z0[k])).sum::<f64>()).fold(f64::INFINITY, f64::min);
        let radius = ring_radius(self, &ring, values, &z0, set);
        let target = if worst(&z_opt) >= MIN_RELATIVE_AREA {
            z_opt
        } else {
            let base = if worst(&z0) >= MIN_RELATIVE_AREA {
                z0.clone()
            } else {
                let center = max_min(d, &lines, radius);
                let zc: Vec<f64> = (0..d).map(|k| z0[k] + center[k]).collect();
                if worst(&zc) <= worst(&z0) {
                    set(values, &z0);
                    return false;
                }
                zc
            };
            if worst(&base) < MIN_RELATIVE_AREA {
                base
            } else {
                // Largest λ with every area ≥ ε along base + λ (z_opt − base): each line bounds λ.
                let dir: Vec<f64> = (0..d).map(|k| z_opt[k] - base[k]).collect();
                let mut lambda: f64 = 1.0;
                for (a, b) in &lines {
                    let at_base = b + (0..d).map(|k| a[k] * (base[k] - z0[k])).sum::<f64>();
                    let slope: f64 = (0..d).map(|k| a[k] * dir[k]).sum();
                    if slope < 0.0 {
                        lambda = lambda.min((at_base - MIN_RELATIVE_AREA) / -slope);
                    }
                }
                let lambda = 0.9 * lambda.max(0.0);
                (0..d).map(|k| base[k] + lambda * dir[k]).collect()
            }
        };
        let flips_before = ring.iter().filter(|&&f| lines_value(&lines, f_index(&ring, f), &z0, &z0, d) <= 0.0).count();
        let flips_after = (0..ring.len()).filter(|&i| lines_value(&lines, i, &target, &z0, d) <= 0.0).count();
        set(values, &target);
        if flips_after > flips_before || !self.winds_once(w, values) {
            set(values, &z0);
            return false;
        }
        true
    }

    /// True when the uv angles at `w`'s corners add up to what its cone
    /// index says ([`super::winds_once`]).
    fn winds_once(&self, w: VertexId, values: &[f64]) -> bool {
        winds_once(self.mesh, w, self.cone_index[w], |h| self.uv(self.corner_vertex[h], values))
    }

    /// Gauss–Seidel sweeps over the vertices of flipped faces and their
    /// neighbourhood (grown by one ring whenever a sweep leaves flips), at
    /// most `max_sweeps`. `values` are by variable index. Returns the stats;
    /// the caller counts the remaining flips.
    pub fn run(&self, values: &mut [f64], max_sweeps: usize) -> UntangleStats {
        let mut stats = UntangleStats::default();
        let mut active = VertexData::filled(self.mesh.vertex_count(), false);
        let mut list: Vec<VertexId> = Vec::new();
        let activate = |v: VertexId, active: &mut VertexData<bool>, list: &mut Vec<VertexId>| {
            if !active[v] {
                active[v] = true;
                list.push(v);
            }
        };
        let mut cache: Vec<[f64; 2]> = (0..self.origin.len() as u32).map(|cv| self.uv(cv, values)).collect();
        let flipped_faces =
            |cache: &[[f64; 2]]| -> Vec<FaceId> { self.mesh.faces().filter(|&f| self.signed_area_of(f, |cv| cache[cv as usize]) <= 0.0).collect() };
        let mut flipped = flipped_faces(&cache);
        for &f in &flipped {
            for v in self.mesh.face_vertices(f) {
                activate(v, &mut active, &mut list);
            }
        }
        let mut clean_sweeps = 0;
        let mut grown = 0;
        while stats.sweeps < max_sweeps && !list.is_empty() {
            stats.sweeps += 1;
            for &v in &list {
                if self.relax(v, values, &cache) {
                    stats.moves += 1;
                    for h in self.mesh.outgoing(v).filter(|&h| self.mesh.face(h).is_some()) {
                        let cv = self.corner_vertex[h];
                        cache[cv as usize] = self.uv(cv, values);
                    }
                }
            }
            flipped = flipped_faces(&cache);
            if flipped.is_empty() {
                // A few more sweeps let the unfolded region relax towards the energy minimum.
                clean_sweeps += 1;
                if clean_sweeps >= 3 {
                    break;
                }
                continue;
            }
            let seeds: Vec<VertexId> = if stats.sweeps % 4 == 0 && grown < 4 {
                grown += 1;
                // Grow: every neighbour of the active set.
                list.iter().flat_map(|&v| self.mesh.outgoing(v).map(|h| self.mesh.head(h))).collect()
            } else {
                flipped.iter().flat_map(|&f| self.mesh.face_vertices(f)).collect()
            };
            for v in seeds {
                activate(v, &mut active, &mut list);
            }
        }
        stats
    }
}

/// The Newton step `−H⁻¹ g` of a 1- or 2-dimensional quadratic; zero if `H` is not positive definite.
fn f_index(ring: &[FaceId], f: FaceId) -> usize {
    ring.iter().position(|&g| g == f).expect("face of the ring")
}

/// Normalized area of ring face `i` at `z` (lines are relative to `z0`).
fn lines_value(lines: &[([f64; 2], f64)], i: usize, z: &[f64], z0: &[f64], d: usize) -> f64 {
    let (a, b) = lines[i];
    b + (0..d).map(|k| a[k] * (z[k] - z0[k])).sum::<f64>()
}

fn newton_step(d: usize, g: [f64; 2], h: [[f64; 2]; 2]) -> [f64; 2] {
    if d == 1 {
        return if h[0][0] > 0.0 { [-g[0] / h[0][0], 0.0] } else { [0.0, 0.0] };
    }
    let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
    if !(h[0][0] > 0.0 && det > 0.0) {
        return [0.0, 0.0];
    }
    [-(h[1][1] * g[0] - h[0][1] * g[1]) / det, -(-h[1][0] * g[0] + h[0][0] * g[1]) / det]
}

/// A trust radius for the move, in the variables' units: 1.5 target edge lengths.
fn ring_radius(
    u: &Untangler<'_>,
    ring: &[FaceId],
    values: &mut [f64],
    z0: &[f64],
    set: impl Fn(&mut [f64], &[f64]),
) -> f64 {
    set(values, z0);
    // The target edge length (√ of the reference area), not the current one: a fold can stretch the ring.
    let mean_area = ring.iter().map(|&f| u.reference[f]).sum::<f64>() / ring.len().max(1) as f64;
    let _ = values;
    1.5 * mean_area.sqrt().max(1e-9)
}

/// `argmax_x min_i (a_i·x + b_i)` over the box |x_k| ≤ `radius` (x relative
/// to the current position), by enumerating the vertices of the linear
/// program: every point where 3 (2D) or 2 (1D) of the lines and box faces
/// meet.
fn max_min(d: usize, lines: &[([f64; 2], f64)], radius: f64) -> [f64; 2] {
    let value = |x: [f64; 2]| lines.iter().map(|(a, b)| a[0] * x[0] + a[1] * x[1] + b).fold(f64::INFINITY, f64::min);
    let inside = |x: [f64; 2]| x.iter().take(d).all(|c| c.abs() <= radius * (1.0 + 1e-9));
    let mut best = [0.0, 0.0];
    let mut best_value = value(best);
    let mut consider = |x: [f64; 2]| {
        if x.iter().all(|c| c.is_finite()) && inside(x) {
            let v = value(x);
            if v > best_value {
                best_value = v;
                best = x;
            }
        }
    };
    if d == 1 {
        consider([radius, 0.0]);
        consider([-radius, 0.0]);
        for i in 0..lines.len() {
            for j in i + 1..lines.len() {
                let (ai, bi) = (lines[i].0[0], lines[i].1);
                let (aj, bj) = (lines[j].0[0], lines[j].1);
                if (ai - aj).abs() > 1e-300 {
                    consider([(bj - bi) / (ai - aj), 0.0]);
                }
            }
        }
        return best;
    }
    for sx in [-radius, radius] {
        for sy in [-radius, radius] {
            consider([sx, sy]);
        }
    }
    // Two lines equal and a box face: x_k fixed, solve for the other coordinate.
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let da = [lines[i].0[0] - lines[j].0[0], lines[i].0[1] - lines[j].0[1]];
            let db = lines[j].1 - lines[i].1;
            for fixed in [-radius, radius] {
                if da[1].abs() > 1e-300 {
                    consider([fixed, (db - da[0] * fixed) / da[1]]);
                }
                if da[0].abs() > 1e-300 {
                    consider([(db - da[1] * fixed) / da[0], fixed]);
                }
            }
            // One line and a box face: the line's value along the face is monotone, so the face's ends (box corners) cover it.
            for k in j + 1..lines.len() {
                // a_i·x + b_i = a_j·x + b_j = a_k·x + b_k.
                let eb = [lines[k].0[0] - lines[j].0[0], lines[k].0[1] - lines[j].0[1]];
                let dbk = lines[j].1 - lines[k].1;
                let det = da[0] * eb[1] - da[1] * eb[0];
                if det.abs() > 1e-300 {
                    // da·x = db, eb·x = −dbk … with the signs of the rows: (a_i − a_j)·x = b_j − b_i, (a_k − a_j)·x = b_j − b_k.
                    let x = [(db * eb[1] - da[1] * dbk) / det, (da[0] * dbk - db * eb[0]) / det];
                    consider(x);
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three half-planes x ≥ 0, y ≥ 0, 1 − x − y ≥ 0: the max–min point is
    /// the incentre-like point where all three are equal, x = y = 1/3.
    #[test]
    fn max_min_finds_the_equalizing_point() {
        let lines = [([1.0, 0.0], 0.0), ([0.0, 1.0], 0.0), ([-1.0, -1.0], 1.0)];
        let x = max_min(2, &lines, 10.0);
        assert!((x[0] - 1.0 / 3.0).abs() < 1e-12 && (x[1] - 1.0 / 3.0).abs() < 1e-12, "{x:?}");
    }

    /// An unbounded direction stops at the trust box.
    #[test]
    fn max_min_respects_the_box() {
        let lines = [([1.0, 0.0], 0.0)];
        let x = max_min(2, &lines, 2.0);
        assert_eq!(x[0], 2.0);
        let x = max_min(1, &[([-1.0, 0.0], 0.5), ([1.0, 0.0], 0.5)], 2.0);
        assert!(x[0].abs() < 1e-12);
    }

    #[test]
    fn newton_step_solves_the_quadratic() {
        // E = x² + xy + y² − x: g = (−1, 0) at 0, H = [[2, 1], [1, 2]] ⇒ step (2/3, −1/3).
        let s = newton_step(2, [-1.0, 0.0], [[2.0, 1.0], [1.0, 2.0]]);
        assert!((s[0] - 2.0 / 3.0).abs() < 1e-12 && (s[1] + 1.0 / 3.0).abs() < 1e-12);
    }
}

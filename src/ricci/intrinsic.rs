//! The intrinsic triangulation the flow runs on: connectivity that edge flips
//! change, *base lengths* l̄ per edge, and conformal factors u per (original)
//! vertex, with current lengths l_ij = e^{(u_i+u_j)/2} · l̄_ij.
//!
//! After a flip, l̄ of the new edge is given by the Ptolemy relation
//! l̄_kl·l̄_ij = l̄_ki·l̄_lj + l̄_jk·l̄_il. Ptolemy is homogeneous in the vertex
//! scale factors (each term carries e^{(u_i+u_j+u_k+u_l)/2}), so applying it
//! to l̄ equals applying it to the current lengths and dividing the factors
//! back out (Gillespie, Springborn, Crane 2021, §3: l̄ are Penner coordinates).
//! Before the flow starts, the input is made intrinsically Delaunay with
//! *Euclidean* flips instead (the new diagonal measured in the unfolded
//! quadrilateral), which keep the input's piecewise flat metric exactly, so
//! that u = 0 is the input geometry and the discrete conformal class is the
//! one of the input's intrinsic Delaunay triangulation, independent of how
//! the input happened to be triangulated (Bobenko, Springborn 2007).
//! Ptolemy flips during the flow keep the decorated surface, hence the
//! conformal class, fixed while u changes.
//!
//! The flip criterion is the intrinsic Delaunay condition α + β ≤ π written as
//! cos α + cos β ≥ 0 with law-of-cosines "cosines", which is defined even when
//! a triangle inequality fails (Delaunay then restores them, ibid. §3.3).

use super::lobachevsky::lobachevsky;
use crate::mesh::{EdgeData, EdgeId, HalfedgeId, HalfedgeMesh, VertexData};
use std::f64::consts::{FRAC_PI_2, PI};

/// Flip when cos α + cos β < −this: a strict margin so that cocircular
/// quadrilaterals (sum 0 up to rounding) are never flipped back and forth.
const DELAUNAY_MARGIN: f64 = 1e-12;

/// How the length of a flipped edge is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FlipKind {
    /// The other diagonal of the unfolded quadrilateral: keeps the metric.
    Euclidean,
    /// Ptolemy's relation on the base lengths: keeps the conformal class.
    Ptolemy,
}

/// Connectivity plus base lengths (Penner coordinates) of the flow's triangulation.
#[derive(Clone, Debug)]
pub(crate) struct IntrinsicTriangulation {
    pub(crate) mesh: HalfedgeMesh,
    pub(crate) base: EdgeData<f64>,
}

/// The three angles of a triangle with sides `l[k]`, `angles[k]` opposite `l[k]`,
/// and twice its cotangents `(l[k+1]² + l[k+2]² − l[k]²) / (2·area)`.
///
/// Angles come from atan2(4·area, a² + b² − c²) with Kahan's Heron area,
/// which keeps full relative accuracy for slivers (acos does not). A
/// violated triangle inequality gives the degenerate limit (0, 0, π) and zero
/// cotangents, the continuous extension of Bobenko, Pinkall, Springborn 2015.
pub(crate) fn triangle_angles(l: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let area = triangle_area(l);
    let mut angles = [0.0; 3];
    let mut cot2 = [0.0; 3];
    for k in 0..3 {
        let (a, b, c) = (l[(k + 1) % 3], l[(k + 2) % 3], l[k]);
        let numerator = a * a + b * b - c * c;
        if area > 0.0 {
            angles[k] = (4.0 * area).atan2(numerator);
            cot2[k] = numerator / (2.0 * area);
        } else {
            angles[k] = if numerator >= 0.0 { 0.0 } else { PI };
        }
    }
    (angles, cot2)
}

/// Twice the cotangents of [`triangle_angles`] alone (no atan2: the Hessian
/// needs only these).
fn triangle_cotangents(l: [f64; 3]) -> [f64; 3] {
    let area = triangle_area(l);
    if !(area > 0.0) {
        return [0.0; 3];
    }
    let inverse = 0.5 / area;
    [0, 1, 2].map(|k| {
        let (a, b, c) = (l[(k + 1) % 3], l[(k + 2) % 3], l[k]);
        (a * a + b * b - c * c) * inverse
    })
}

/// Kahan's Heron area, as `mesh::triangle_area_from_lengths`, with the three
/// lengths ordered by compare-and-swap: this runs 3–6 times per face in every
/// evaluation of the flow, where a general sort call is measurably slower.
fn triangle_area(l: [f64; 3]) -> f64 {
    let [mut a, mut b, mut c] = l;
    if a < b {
        std::mem::swap(&mut a, &mut b);
    }
    if b < c {
        std::mem::swap(&mut b, &mut c);
    }
    if a < b {
        std::mem::swap(&mut a, &mut b);
    }
    // a ≥ b ≥ c: the parenthesization that keeps full relative accuracy.
    let product = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    if product <= 0.0 || !product.is_finite() {
        0.0
    } else {
        0.25 * product.sqrt()
    }
}

/// Energy, gradient and residual of the flow at one `u`; see [`evaluate`].
#[derive(Clone, Debug)]
pub(crate) struct Evaluation {
    /// E(u), Eq. (E) in [`evaluate`].
    pub(crate) energy: f64,
    /// Σ of the absolute values of the terms of E: its rounding scale.
    pub(crate) magnitude: f64,
    /// ∂E/∂u_v = K_v(u) − K̄_v.
    pub(crate) gradient: VertexData<f64>,
    /// max_v |K̄_v − K_v(u)| (infinite when anything is not finite).
    pub(crate) residual: f64,
    /// Faces whose lengths violate a triangle inequality (zero area). Interior
    /// edges are Delaunay after flipping, which rules these out, but a face on
    /// the boundary can still degenerate since boundary edges never flip.
    pub(crate) degenerate_faces: usize,
}

impl IntrinsicTriangulation {
    /// The input mesh with its Euclidean edge lengths.
    pub(crate) fn new(mesh: HalfedgeMesh, base: EdgeData<f64>) -> Self {
        IntrinsicTriangulation { mesh, base }
    }

    /// Current length of the edge of `h`.
    #[inline]
    fn length(&self, u: &VertexData<f64>, h: HalfedgeId) -> f64 {
        let (a, b) = (self.mesh.tail(h), self.mesh.head(h));
        self.base[self.mesh.edge(h)] * (0.5 * (u[a] + u[b])).exp()
    }

    /// Current lengths l = e^{(u_i+u_j)/2} l̄ of every edge.
    pub(crate) fn lengths(&self, u: &VertexData<f64>) -> EdgeData<f64> {
        EdgeData::from_vec(self.mesh.edges().map(|e| self.length(u, self.mesh.edge_halfedge(e))).collect())
    }

    /// The current lengths of the three edges of the face of interior halfedge `h0`.
    fn face_lengths(&self, u: &VertexData<f64>, hs: [HalfedgeId; 3]) -> [f64; 3] {
        hs.map(|h| self.length(u, h))
    }

    /// cos α + cos β for interior edge `e` (α, β the angles opposite it), in
    /// law-of-cosines form; None for an edge that cannot be flipped.
    fn delaunay_quantity(&self, u: &VertexData<f64>, e: EdgeId) -> Option<f64> {
        let h = self.mesh.edge_halfedge(e);
        let t = self.mesh.twin(h);
        if self.mesh.is_boundary_halfedge(h) || self.mesh.is_boundary_halfedge(t) {
            return None;
        }
        if self.mesh.face(h) == self.mesh.face(t) {
            return None;
        }
        let le = self.length(u, h);
        let cosine = |g: HalfedgeId| {
            let (a, b) = (self.length(u, self.mesh.next(g)), self.length(u, self.mesh.prev(g)));
            // (a² + b² − e²)/(2ab), written to avoid overflow of the squares.
            0.5 * (a / b + b / a - (le / a) * (le / b))
        };
        Some(cosine(h) + cosine(t))
    }

    /// Flips edges until every interior edge is Delaunay for the metric of `u`,
    /// updating base lengths by Ptolemy. Returns the number of flips, or None
    /// when more than `limit` flips were needed (which exact arithmetic rules
    /// out; it signals non-finite lengths).
    pub(crate) fn make_delaunay(&mut self, u: &VertexData<f64>, kind: FlipKind, limit: usize) -> Option<usize> {
        let mut stack: Vec<EdgeId> = self.mesh.edges().rev().collect();
        let mut queued = EdgeData::filled(self.mesh.edge_count(), true);
        let mut flips = 0;
        while let Some(e) = stack.pop() {
            queued[e] = false;
            let Some(q) = self.delaunay_quantity(u, e) else { continue };
            if q.is_nan() {
                return None;
            }
            if q >= -DELAUNAY_MARGIN {
                continue;
            }
            let h = self.mesh.edge_halfedge(e);
            let t = self.mesh.twin(h);
            let outer = [self.mesh.next(h), self.mesh.prev(h), self.mesh.next(t), self.mesh.prev(t)];
            let [jk, ki, il, lj] = outer.map(|g| self.base[self.mesh.edge(g)]);
            let flipped = match kind {
                FlipKind::Ptolemy => (ki * lj + jk * il) / self.base[e],
                FlipKind::Euclidean => self.euclidean_diagonal(u, h),
            };
            if !(flipped.is_finite() && flipped > 0.0) {
                return None;
            }
            if !self.mesh.flip_edge(e) {
                continue;
            }
            self.base[e] = flipped;
            flips += 1;
            if flips > limit {
                return None;
            }
            for g in outer {
                let f = self.mesh.edge(g);
                if !queued[f] {
                    queued[f] = true;
                    stack.push(f);
                }
            }
        }
        Some(flips)
    }

    /// Base length of the diagonal k–l that flipping the edge of `h` (i→j,
    /// faces i j k and j i l) creates, measured in the quadrilateral unfolded
    /// into the plane with the current metric, then divided by e^{(u_k+u_l)/2}.
    fn euclidean_diagonal(&self, u: &VertexData<f64>, h: HalfedgeId) -> f64 {
        let m = &self.mesh;
        let t = m.twin(h);
        let l_ij = self.length(u, h);
        let (l_jk, l_ki) = (self.length(u, m.next(h)), self.length(u, m.prev(h)));
        let (l_il, l_lj) = (self.length(u, m.next(t)), self.length(u, m.prev(t)));
        // Angles at i in both triangles (opposite j–k and l–j respectively).
        let (above, _) = triangle_angles([l_jk, l_ki, l_ij]);
        let (below, _) = triangle_angles([l_lj, l_ij, l_il]);
        let (a, b) = (above[0], below[0]);
        let k = (l_ki * a.cos(), l_ki * a.sin());
        let l = (l_il * b.cos(), -l_il * b.sin());
        let diagonal = (k.0 - l.0).hypot(k.1 - l.1);
        let (vk, vl) = (m.tail(m.prev(h)), m.tail(m.prev(t)));
        diagonal / (0.5 * (u[vk] + u[vl])).exp()
    }

    /// Energy and gradient of the flow at `u`.
    ///
    /// Per triangle with log-lengths x_k = log l_k and opposite angles α_k,
    /// f(x) = Σ_k (α_k x_k + Л(α_k)) satisfies ∂f/∂x_k = α_k (by the law of
    /// sines, x_k − log(2 sin α_k) = log R is the same for all k and Σ dα_k = 0;
    /// Springborn, Schröder, Pinkall 2008, Eq. 8). Since ∂x_k/∂u_i = ½ for
    /// the two edges at i, ∂/∂u_i [f − (π/2) Σ_k x_k] = ½(π − θ_i) − π/2 = −θ_i/2.
    /// Hence
    ///
    /// ```text
    /// (E)  E(u) = 2 Σ_faces Σ_k ((α_k − π/2) x_k + Л(α_k)) + Σ_v (c_v − K̄_v) u_v
    /// ```
    ///
    /// with c_v = 2π inside, π on the boundary, has ∂E/∂u_v = c_v − Σθ − K̄_v
    /// = K_v − K̄_v (paper Eq. 2), and it is convex with Hessian the cotangent
    /// Laplacian with the weights of [`Self::cotan_weights`]. It equals the paper's Eq. 6 up to sign
    /// and a constant: we minimize, so the Newton step solves H δu = K̄ − K.
    pub(crate) fn evaluate(&self, u: &VertexData<f64>, targets: &VertexData<f64>) -> Evaluation {
        let m = &self.mesh;
        let mut gradient =
            VertexData::from_vec(m.vertices().map(|v| if m.is_boundary_vertex(v) { PI } else { 2.0 * PI }).collect());
        let mut energy = 0.0;
        let mut magnitude = 0.0;
        let mut degenerate_faces = 0;
        for v in m.vertices() {
            let term = (gradient[v] - targets[v]) * u[v];
            energy += term;
            magnitude += term.abs();
            gradient[v] -= targets[v];
        }
        for f in m.faces() {
            let hs = m.face_halfedges(f);
            let l = self.face_lengths(u, hs);
            let (alpha, cot2) = triangle_angles(l);
            if cot2 == [0.0; 3] {
                degenerate_faces += 1;
            }
            for k in 0..3 {
                let term = 2.0 * ((alpha[k] - FRAC_PI_2) * l[k].ln() + lobachevsky(alpha[k]));
                energy += term;
                magnitude += term.abs();
                // The angle opposite hs[k] sits at the tail of its previous halfedge.
                gradient[m.tail(hs[(k + 2) % 3])] -= alpha[k];
            }
        }
        let residual = gradient.as_slice().iter().fold(0.0_f64, |r, g| if g.is_finite() { r.max(g.abs()) } else { f64::INFINITY });
        let residual = if energy.is_finite() { residual } else { f64::INFINITY };
        Evaluation { energy, magnitude, gradient, residual, degenerate_faces }
    }

    /// The edge weights of the Hessian of E (paper Eq. 7): the cotangent
    /// Laplacian has off-diagonal −w_ij with w_ij = ½(cot α + cot β) (one
    /// term on the boundary) and diagonal Σ_j w_ij; see `linear::HessianPattern`.
    pub(crate) fn cotan_weights(&self, u: &VertexData<f64>) -> EdgeData<f64> {
        let m = &self.mesh;
        let mut weights = EdgeData::filled(m.edge_count(), 0.0);
        for f in m.faces() {
            let hs = m.face_halfedges(f);
            let cot2 = triangle_cotangents(self.face_lengths(u, hs));
            for k in 0..3 {
                // ½ cot α_k belongs to the edge opposite α_k; cot2 holds 2 cot.
                weights[m.edge(hs[k])] += 0.25 * cot2[k];
            }
        }
        weights
    }

    /// Total area of the metric of `u`.
    pub(crate) fn area(&self, u: &VertexData<f64>) -> f64 {
        self.mesh
            .faces()
            .map(|f| {
                triangle_area(self.face_lengths(u, self.mesh.face_halfedges(f)))
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{IndexedMesh, SurfaceMesh, VertexId};

    /// A coarse, irregular torus of revolution: every vertex interior, angles non-degenerate.
    fn torus(n: usize, m: usize) -> SurfaceMesh {
        let mut positions = Vec::new();
        for i in 0..n {
            for j in 0..m {
                let (s, t) = (2.0 * PI * i as f64 / n as f64, 2.0 * PI * (j as f64 + 0.3 * i as f64) / m as f64);
                let r = 2.0 + 0.8 * t.cos() + 0.1 * (3.0 * s).sin();
                positions.push([r * s.cos(), r * s.sin(), 0.8 * t.sin()]);
            }
        }
        let id = |i: usize, j: usize| ((i % n) * m + j % m) as u32;
        let mut triangles = Vec::new();
        for i in 0..n {
            for j in 0..m {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap()
    }

    fn perturbation(n: usize, scale: f64) -> VertexData<f64> {
        VertexData::from_vec((0..n).map(|i| scale * ((i as f64 * 1.7).sin() + 0.3 * (i as f64 * 0.37).cos())).collect())
    }

    #[test]
    fn gradient_matches_finite_differences_of_energy() {
        let mesh = torus(7, 5);
        let tri = IntrinsicTriangulation::new(mesh.connectivity().clone(), mesh.edge_lengths());
        let n = mesh.vertex_count();
        let u = perturbation(n, 0.05);
        let targets = VertexData::from_vec((0..n).map(|i| 0.01 * (i as f64).cos()).collect());
        let at = tri.evaluate(&u, &targets);
        let h = 1e-5;
        for v in [0, 3, 11, n - 1] {
            let mut up = u.clone();
            up.as_mut_slice()[v] += h;
            let mut down = u.clone();
            down.as_mut_slice()[v] -= h;
            let fd = (tri.evaluate(&up, &targets).energy - tri.evaluate(&down, &targets).energy) / (2.0 * h);
            let g = at.gradient.as_slice()[v];
            assert!((fd - g).abs() < 1e-7 * (1.0 + g.abs()), "vertex {v}: fd {fd} vs gradient {g}");
        }
    }

    #[test]
    fn hessian_matches_finite_differences_of_gradient() {
        let mesh = torus(6, 5);
        let tri = IntrinsicTriangulation::new(mesh.connectivity().clone(), mesh.edge_lengths());
        let n = mesh.vertex_count();
        let u = perturbation(n, 0.05);
        let targets = VertexData::filled(n, 0.0);
        // Pin the last vertex: the other rows keep their numbers.
        let pattern = crate::ricci::linear::HessianPattern::new(&tri.mesh, VertexId((n - 1) as u32));
        let hessian = pattern.assemble(&tri.cotan_weights(&u));
        let h = 1e-6;
        let mut checked_off_diagonal = 0;
        for j in [0, 7, n - 2] {
            let mut up = u.clone();
            up.as_mut_slice()[j] += h;
            let mut down = u.clone();
            down.as_mut_slice()[j] -= h;
            let (gp, gm) = (tri.evaluate(&up, &targets).gradient, tri.evaluate(&down, &targets).gradient);
            for i in 0..n - 1 {
                let fd = (gp.as_slice()[i] - gm.as_slice()[i]) / (2.0 * h);
                let exact = hessian.get(i, j).copied().unwrap_or(0.0);
                assert!((fd - exact).abs() < 1e-6, "H[{i},{j}]: fd {fd} vs {exact}");
                if i != j && exact.abs() > 1e-3 {
                    checked_off_diagonal += 1;
                }
            }
        }
        assert!(checked_off_diagonal >= 12);
    }

    #[test]
    fn euclidean_flips_keep_curvature_and_energy() {
        // Euclidean flips change the triangulation but not the metric of the
        // polyhedral surface: curvature at every vertex stays. (E itself is a
        // function of the triangulation; it is continuous only across flips
        // of cocircular quadrilaterals, which is where the flow flips.)
        let mesh = torus(9, 4);
        let mut tri = IntrinsicTriangulation::new(mesh.connectivity().clone(), mesh.edge_lengths());
        let n = mesh.vertex_count();
        let u = VertexData::filled(n, 0.0);
        let targets = VertexData::filled(n, 0.0);
        let before = tri.evaluate(&u, &targets);
        let flips = tri.make_delaunay(&u, FlipKind::Euclidean, 10_000).unwrap();
        assert!(flips > 0, "the skewed torus is not Delaunay");
        let after = tri.evaluate(&u, &targets);
        for v in 0..n {
            assert!((before.gradient.as_slice()[v] - after.gradient.as_slice()[v]).abs() < 1e-12);
        }
        assert_eq!(tri.make_delaunay(&u, FlipKind::Euclidean, 10_000), Some(0), "idempotent");
        for e in tri.mesh.edges() {
            assert!(tri.delaunay_quantity(&u, e).unwrap() >= -DELAUNAY_MARGIN);
        }
    }

    #[test]
    fn ptolemy_flips_restore_triangle_inequalities() {
        // A large u breaks triangle inequalities of the input triangulation;
        // Ptolemy flips to Delaunay restore them (Gillespie et al. 2021, §3.3).
        let mesh = torus(8, 5);
        let mut tri = IntrinsicTriangulation::new(mesh.connectivity().clone(), mesh.edge_lengths());
        let n = mesh.vertex_count();
        let u = perturbation(n, 1.5);
        let broken = tri.mesh.faces().any(|f| {
            let [a, b, c] = tri.face_lengths(&u, tri.mesh.face_halfedges(f));
            a >= b + c || b >= a + c || c >= a + b
        });
        assert!(broken, "the test needs a metric that is not a triangulation yet");
        let flips = tri.make_delaunay(&u, FlipKind::Ptolemy, 100_000).unwrap();
        assert!(flips > 0);
        for f in tri.mesh.faces() {
            let [a, b, c] = tri.face_lengths(&u, tri.mesh.face_halfedges(f));
            assert!(a < b + c && b < a + c && c < a + b, "face {f}: {a} {b} {c}");
        }
        // Ptolemy is an involution: flipping an edge twice restores its base length.
        let e = EdgeId(0);
        let before = tri.base[e];
        for _ in 0..2 {
            let h = tri.mesh.edge_halfedge(e);
            let t = tri.mesh.twin(h);
            let [jk, ki, il, lj] =
                [tri.mesh.next(h), tri.mesh.prev(h), tri.mesh.next(t), tri.mesh.prev(t)].map(|g| tri.base[tri.mesh.edge(g)]);
            let flipped = (ki * lj + jk * il) / tri.base[e];
            assert!(tri.mesh.flip_edge(e));
            tri.base[e] = flipped;
        }
        assert!((tri.base[e] - before).abs() < 1e-12 * before);
    }
}

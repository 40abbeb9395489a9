//! Geometry of a triangle mesh: extrinsic quantities from vertex positions,
//! and intrinsic ones from edge lengths alone.
//!
//! The intrinsic functions ([`corner_angles`], [`cotan_weights`],
//! [`angle_defects`]) take a [`HalfedgeMesh`] and an [`EdgeData`] of lengths,
//! so the same code serves the input mesh and the Ricci flow's flipped
//! intrinsic triangulation with its conformally scaled lengths.

use super::halfedge::HalfedgeMesh;
use super::ids::{EdgeData, FaceData, HalfedgeData, HalfedgeId, VertexData, VertexId};
use nalgebra::Vector3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::PI;

/// A point or vector in 3D.
pub type Vec3 = Vector3<f64>;

/// Length of every edge from vertex positions.
pub fn edge_lengths(mesh: &HalfedgeMesh, positions: &VertexData<Vec3>) -> EdgeData<f64> {
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| {
                let [a, b] = mesh.edge_vertices(e);
                (positions[b] - positions[a]).norm()
            })
            .collect(),
    )
}

/// The interior angle of a triangle with sides `a`, `b` opposite side `c`
/// (law of cosines, paper Eq. 5). The cosine is clamped to [-1, 1] so that
/// rounding never takes `acos` out of its domain; a violated triangle
/// inequality yields 0 or π, the limit of the degenerate triangle.
#[inline]
pub fn angle_from_lengths(a: f64, b: f64, c: f64) -> f64 {
    let denominator = 2.0 * a * b;
    if denominator <= 0.0 || !denominator.is_finite() {
        return 0.0;
    }
    ((a * a + b * b - c * c) / denominator).clamp(-1.0, 1.0).acos()
}

/// Corner angle of every interior halfedge: the angle at `tail(h)` inside
/// `face(h)`. Boundary halfedges get 0. The angle *opposite* `h` is the
/// corner angle of `prev(h)`.
pub fn corner_angles(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>) -> HalfedgeData<f64> {
    let mut angles = HalfedgeData::filled(mesh.halfedge_count(), 0.0);
    for f in mesh.faces() {
        let [h0, h1, h2] = mesh.face_halfedges(f);
        let [l0, l1, l2] = [h0, h1, h2].map(|h| lengths[mesh.edge(h)]);
        // The corner at tail(h0) lies between h0 and h2, opposite h1.
        angles[h0] = angle_from_lengths(l0, l2, l1);
        angles[h1] = angle_from_lengths(l1, l0, l2);
        angles[h2] = angle_from_lengths(l2, l1, l0);
    }
    angles
}

/// The angle opposite halfedge `h` in its face (0 for a boundary halfedge).
#[inline]
pub fn opposite_angle(mesh: &HalfedgeMesh, angles: &HalfedgeData<f64>, h: HalfedgeId) -> f64 {
    if mesh.is_boundary_halfedge(h) {
        0.0
    } else {
        angles[mesh.prev(h)]
    }
}

/// Cotangent of the angle opposite `h`, 0 for a boundary halfedge.
///
/// Uses cot θ = (a² + b² − c²) / (4·area) with Heron's area, which stays
/// accurate for slivers where `1 / tan(acos(..))` loses digits.
pub fn halfedge_cotan(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>, h: HalfedgeId) -> f64 {
    if mesh.is_boundary_halfedge(h) {
        return 0.0;
    }
    let c = lengths[mesh.edge(h)];
    let a = lengths[mesh.edge(mesh.next(h))];
    let b = lengths[mesh.edge(mesh.prev(h))];
    let area = triangle_area_from_lengths(a, b, c);
    if area <= 0.0 {
        return 0.0;
    }
    (a * a + b * b - c * c) / (4.0 * area)
}

/// Cotan weight ½(cot α + cot β) of every edge (paper Eq. 7; one term on the boundary).
pub fn cotan_weights(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>) -> EdgeData<f64> {
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| {
                let h = mesh.edge_halfedge(e);
                0.5 * (halfedge_cotan(mesh, lengths, h) + halfedge_cotan(mesh, lengths, mesh.twin(h)))
            })
            .collect(),
    )
}

/// Area of a triangle from its side lengths (Heron, in the numerically
/// stable ordering of Kahan); 0 when the triangle inequality fails.
pub fn triangle_area_from_lengths(a: f64, b: f64, c: f64) -> f64 {
    let mut s = [a, b, c];
    s.sort_by(|x, y| y.total_cmp(x));
    let [a, b, c] = s;
    let product = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    if product <= 0.0 || !product.is_finite() {
        0.0
    } else {
        0.25 * product.sqrt()
    }
}

/// Area of every face from edge lengths.
pub fn face_areas(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>) -> FaceData<f64> {
    FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let [a, b, c] = mesh.face_halfedges(f).map(|h| lengths[mesh.edge(h)]);
                triangle_area_from_lengths(a, b, c)
            })
            .collect(),
    )
}

/// Discrete Gaussian curvature of every vertex (paper Eq. 2): the angle
/// defect 2π − Σθ at interior vertices, and the geodesic curvature π − Σθ at
/// boundary vertices. Gauss–Bonnet: the sum is 2π·χ.
pub fn angle_defects(mesh: &HalfedgeMesh, angles: &HalfedgeData<f64>) -> VertexData<f64> {
    let mut defect = VertexData::from_vec(
        mesh.vertices().map(|v| if mesh.is_boundary_vertex(v) { PI } else { 2.0 * PI }).collect(),
    );
    for h in mesh.interior_halfedges() {
        defect[mesh.tail(h)] -= angles[h];
    }
    defect
}

/// Unnormalized normal (twice the area times the unit normal) of every face.
pub fn face_area_normals(mesh: &HalfedgeMesh, positions: &VertexData<Vec3>) -> FaceData<Vec3> {
    FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let [a, b, c] = mesh.face_vertices(f).map(|v| positions[v]);
                (b - a).cross(&(c - a))
            })
            .collect(),
    )
}

/// Unit normal of every face (zero for a face of zero area).
pub fn face_normals(mesh: &HalfedgeMesh, positions: &VertexData<Vec3>) -> FaceData<Vec3> {
    face_area_normals(mesh, positions).map(|n| n.try_normalize(0.0).unwrap_or_else(Vec3::zeros))
}

/// Dihedral angle of every edge: the angle between the two face normals, in
/// [0, π]; 0 on a flat edge, π/2 on a cube edge. Boundary edges get 0.
pub fn dihedral_angles(mesh: &HalfedgeMesh, normals: &FaceData<Vec3>) -> EdgeData<f64> {
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| match mesh.edge_faces(e) {
                (Some(f), Some(g)) => {
                    let (n, m) = (normals[f], normals[g]);
                    // atan2 of |n × m| and n·m is accurate near 0 and π, unlike acos.
                    n.cross(&m).norm().atan2(n.dot(&m))
                }
                _ => 0.0,
            })
            .collect(),
    )
}

/// Signed dihedral angle of every edge: positive where the surface is convex
/// across the edge (normals turn away from each other), negative where concave.
pub fn signed_dihedral_angles(
    mesh: &HalfedgeMesh,
    positions: &VertexData<Vec3>,
    normals: &FaceData<Vec3>,
) -> EdgeData<f64> {
    let unsigned = dihedral_angles(mesh, normals);
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| {
                let h = mesh.edge_halfedge(e);
                let (Some(f), Some(_)) = mesh.edge_faces(e) else { return 0.0 };
                // The vertex opposite e across the twin face lies below f's plane when convex.
                let across = positions[mesh.tail(mesh.prev(mesh.twin(h)))];
                let on_edge = positions[mesh.tail(h)];
                let side = normals[f].dot(&(across - on_edge));
                if side > 0.0 {
                    -unsigned[e]
                } else {
                    unsigned[e]
                }
            })
            .collect(),
    )
}

/// Axis-aligned bounding box `(min, max)` of the positions.
pub fn bounding_box(positions: &[Vec3]) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for p in positions {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// Lowers `values` along the edges by Dijkstra's algorithm from `sources`
/// (each starting at its current value): afterwards
/// `values[w] ≤ values[v] + weights[e]` across every edge `e = vw`.
/// One source at 0 and the edge lengths give geodesic distances along
/// edges; every vertex a source and scaled lengths grade a sizing field.
/// O((V + E) log V).
pub fn lower_along_edges(
    mesh: &HalfedgeMesh,
    weights: &EdgeData<f64>,
    sources: impl IntoIterator<Item = VertexId>,
    values: &mut VertexData<f64>,
) {
    #[derive(PartialEq)]
    struct Candidate(f64, VertexId);
    impl Eq for Candidate {}
    impl PartialOrd for Candidate {
        fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Candidate {
        // Reversed: BinaryHeap is a max-heap and Dijkstra pops the smallest.
        fn cmp(&self, other: &Self) -> Ordering {
            other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
        }
    }
    let mut heap: BinaryHeap<Candidate> = sources.into_iter().map(|v| Candidate(values[v], v)).collect();
    while let Some(Candidate(d, v)) = heap.pop() {
        if d > values[v] {
            continue;
        }
        for h in mesh.outgoing(v) {
            let w = mesh.head(h);
            let dw = d + weights[mesh.edge(h)];
            if dw < values[w] {
                values[w] = dw;
                heap.push(Candidate(dw, w));
            }
        }
    }
}

/// Barycentric weights of `p` (on or near triangle `t`).
pub fn barycentric(p: &Vec3, t: &[Vec3; 3]) -> [f64; 3] {
    let (v0, v1, v2) = (t[1] - t[0], t[2] - t[0], p - t[0]);
    let (d00, d01, d11) = (v0.dot(&v0), v0.dot(&v1), v1.dot(&v1));
    let (d20, d21) = (v2.dot(&v0), v2.dot(&v1));
    let denominator = d00 * d11 - d01 * d01;
    if denominator.abs() <= f64::MIN_POSITIVE {
        return [1.0 / 3.0; 3];
    }
    let y = ((d11 * d20 - d01 * d21) / denominator).clamp(0.0, 1.0);
    let z = ((d00 * d21 - d01 * d20) / denominator).clamp(0.0, 1.0 - y);
    [1.0 - y - z, y, z]
}

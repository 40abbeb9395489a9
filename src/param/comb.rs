//! Face frames, period jumps, singularity indices, and combing the cross
//! field into the cut disk (the paper's F̃, §3.3).
//!
//! A cross in face `f` is the angle `θ_f` in the face frame
//! `e1 = unit(face_halfedge(f))`, `e2 = n × e1`; its four directions are
//! `θ_f + k·π/2`. Crossing edge `e` from `f` to `g`, discrete parallel
//! transport (unfolding the two triangles about `e`) maps the angle `φ` in
//! `f` to `φ − a_f + a_g`, where `a_x` is the angle of the edge's direction in
//! `x`'s frame. The period jump `p_e ∈ {0..3}` is the rotation left over:
//! `θ_g ≈ θ_f − a_f + a_g + p_e·π/2`.

use crate::mesh::{EdgeData, EdgeId, FaceData, FaceId, HalfedgeMesh, Vec3, VertexData};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// An orthonormal tangent frame per face, with the face normal.
#[derive(Clone, Debug)]
pub struct FaceFrames {
    /// `unit(face_halfedge(f))`.
    pub e1: FaceData<Vec3>,
    /// `n × e1`.
    pub e2: FaceData<Vec3>,
}

impl FaceFrames {
    /// The frames of every face of `mesh` with `positions`.
    pub fn new(mesh: &HalfedgeMesh, positions: &VertexData<Vec3>) -> Self {
        let mut e1 = Vec::with_capacity(mesh.face_count());
        let mut e2 = Vec::with_capacity(mesh.face_count());
        for f in mesh.faces() {
            let [a, b, c] = mesh.face_vertices(f).map(|v| positions[v]);
            let x = (b - a).normalize();
            let n = (b - a).cross(&(c - a)).normalize();
            e1.push(x);
            e2.push(n.cross(&x));
        }
        FaceFrames { e1: FaceData::from_vec(e1), e2: FaceData::from_vec(e2) }
    }

    /// Angle of the 3D tangent vector `d` in the frame of `f`.
    pub fn angle_of(&self, f: FaceId, d: Vec3) -> f64 {
        d.dot(&self.e2[f]).atan2(d.dot(&self.e1[f]))
    }

    /// 2D coordinates of the 3D vector `d` in the frame of `f`.
    pub fn coords(&self, f: FaceId, d: Vec3) -> [f64; 2] {
        [d.dot(&self.e1[f]), d.dot(&self.e2[f])]
    }
}

/// Wraps an angle into (−π, π].
pub fn wrap(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI {
        a - TAU
    } else {
        a
    }
}

/// Per interior edge `e`, with `f = face(edge_halfedge(e))`, `g` the other
/// face: the transport angle `ρ_e = a_g − a_f` (so `φ ↦ φ + ρ_e`).
pub fn transport_angles(mesh: &HalfedgeMesh, positions: &VertexData<Vec3>, frames: &FaceFrames) -> EdgeData<f64> {
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| match mesh.edge_faces(e) {
                (Some(f), Some(g)) => {
                    let [a, b] = mesh.edge_vertices(e);
                    let d = positions[b] - positions[a];
                    frames.angle_of(g, d) - frames.angle_of(f, d)
                }
                _ => 0.0,
            })
            .collect(),
    )
}

/// Per interior edge: the period jump `p_e` and the residual rotation
/// `δ_e = θ_g − θ_f − ρ_e − p_e·π/2` of the field relative to parallel
/// transport. Without `given` jumps, p_e is the rounded rotation and
/// δ_e ∈ (−π/4, π/4]; with them, p_e is the representative of the given
/// jump (mod 4) nearest to the rotation, and δ_e can be larger where the
/// given jump is not the rounded one.
pub fn period_jumps(
    mesh: &HalfedgeMesh,
    theta: &FaceData<f64>,
    transport: &EdgeData<f64>,
    given: Option<&EdgeData<u8>>,
) -> (EdgeData<u8>, EdgeData<f64>) {
    let mut jump = EdgeData::filled(mesh.edge_count(), 0u8);
    let mut residual = EdgeData::filled(mesh.edge_count(), 0.0);
    for e in mesh.edges() {
        if let (Some(f), Some(g)) = mesh.edge_faces(e) {
            let d = theta[g] - theta[f] - transport[e];
            let rounded = (d / FRAC_PI_2).round();
            let p = match given {
                // rounded + the signed offset (−1, 0, 1 or 2) to the given class.
                Some(given) => rounded + ((given[e] as f64 - rounded).rem_euclid(4.0) + 1.0).rem_euclid(4.0) - 1.0,
                None => rounded,
            };
            jump[e] = (p as i64).rem_euclid(4) as u8;
            residual[e] = d - p * FRAC_PI_2;
        }
    }
    (jump, residual)
}

/// Index of the field at every interior vertex, in quarter turns:
/// `round(2·(K_v + Σ δ_e)/π)` with `K_v` the angle defect and `δ_e` the field's
/// rotation relative to transport along the fan, walked CCW. A cube corner
/// (K = π/2, parallel field) has index +1. Boundary vertices get 0.
pub fn vertex_indices(
    mesh: &HalfedgeMesh,
    defects: &VertexData<f64>,
    residual: &EdgeData<f64>,
) -> VertexData<i32> {
    VertexData::from_vec(
        mesh.vertices()
            .map(|v| {
                if mesh.is_boundary_vertex(v) {
                    return 0;
                }
                let mut turning = 0.0;
                for h in mesh.outgoing(v) {
                    // CCW around v we cross edge(h) from face(twin(h)) into face(h).
                    let e = mesh.edge(h);
                    let forward = mesh.face(mesh.twin(mesh.edge_halfedge(e))) == mesh.face(h);
                    turning += if forward { residual[e] } else { -residual[e] };
                }
                (2.0 * (defects[v] + turning) / PI).round() as i32
            })
            .collect(),
    )
}

/// Combs the field over the faces of the cut disk: a rotation index `k_f` per
/// face so that `θ̃_f = θ_f + k_f·π/2` needs no period jump across any edge
/// for which `crossable(e)` holds (the non-cut interior edges). Returns
/// `k` and, per edge, the residual jump `r_e = p_e + k_g − k_f (mod 4)`, which
/// is 0 on every crossable edge when the disk contains no singularity.
pub fn comb(mesh: &HalfedgeMesh, jump: &EdgeData<u8>, crossable: impl Fn(EdgeId) -> bool) -> (FaceData<u8>, EdgeData<u8>) {
    let mut k = FaceData::filled(mesh.face_count(), u8::MAX);
    let mut queue = std::collections::VecDeque::new();
    for seed in mesh.faces() {
        if k[seed] != u8::MAX {
            continue;
        }
        k[seed] = 0;
        queue.push_back(seed);
        while let Some(f) = queue.pop_front() {
            for h in mesh.face_halfedges(f) {
                let e = mesh.edge(h);
                let Some(g) = mesh.face(mesh.twin(h)) else { continue };
                if !crossable(e) || k[g] != u8::MAX {
                    continue;
                }
                // p is the jump from f to g: the canonical one, or its inverse.
                let p = if mesh.face(mesh.edge_halfedge(e)) == Some(f) { jump[e] } else { (4 - jump[e]) % 4 };
                k[g] = (k[f] + 4 - p) % 4;
                queue.push_back(g);
            }
        }
    }
    let residual = EdgeData::from_vec(
        mesh.edges()
            .map(|e| match mesh.edge_faces(e) {
                (Some(f), Some(g)) => (jump[e] + k[g] + 4 - k[f]) % 4,
                _ => 0,
            })
            .collect(),
    );
    (k, residual)
}

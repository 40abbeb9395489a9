//! Target curvatures K̄ per vertex: the cone angles of the flat metric.
//!
//! Interior vertex: K̄_v is the target angle defect 2π − Σθ (0 = flat,
//! +π/2 = valence-3 cone, −π/2 = valence-5 cone). Boundary vertex: K̄_v is the
//! target geodesic curvature π − Σθ (0 = straight, +π/2 = convex right-angle
//! corner, −π/2 = concave one). Gauss–Bonnet: Σ_v K̄_v = 2πχ, checked by
//! [`CurvatureTargets::check`] before any solve.

use crate::error::Error;
use crate::mesh::{lower_along_edges, topology, EdgeData, HalfedgeMesh, VertexData, VertexId};
use std::f64::consts::{FRAC_PI_2, PI};

/// Target curvature per vertex; see the [module docs](self).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CurvatureTargets {
    /// K̄ per vertex, radians.
    pub target: VertexData<f64>,
}

/// Neumaier's compensated sum, so that Gauss–Bonnet can be checked to 1e-12
/// on meshes with 10⁵ vertices.
fn compensated_sum(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut compensation) = (0.0_f64, 0.0_f64);
    for x in values {
        let t = sum + x;
        compensation += if sum.abs() >= x.abs() { (sum - t) + x } else { (x - t) + sum };
        sum = t;
    }
    sum + compensation
}

impl CurvatureTargets {
    /// K̄_v = q_v·π/2 from indices in quarter units (the cross field's
    /// `vertex_index`; Σ q = 4χ makes Gauss–Bonnet exact).
    ///
    /// # Panics
    /// If `quarters` does not have one entry per vertex.
    pub fn from_quarter_indices(mesh: &HalfedgeMesh, quarters: &VertexData<i32>) -> Self {
        assert_eq!(quarters.len(), mesh.vertex_count(), "one index per vertex");
        CurvatureTargets { target: quarters.map(|&q| q as f64 * FRAC_PI_2) }
    }

    /// All targets zero: the flat metric, possible only when χ = 0.
    pub fn flat(mesh: &HalfedgeMesh) -> Self {
        CurvatureTargets { target: VertexData::filled(mesh.vertex_count(), 0.0) }
    }

    /// The targets for a run "with no cones" (the paper's Fig. 1, left): the
    /// least curvature concentration Gauss–Bonnet allows.
    /// - With boundary: interior flat; the boundary carries 2πχ as geodesic
    ///   curvature proportional to each vertex's share of boundary length
    ///   (half of its two boundary edges), i.e. a disk maps to a circle.
    /// - Closed, χ = 0: flat everywhere, no cone at all.
    /// - Closed, χ > 0 (sphere): 3 cones of 4π/3 at vertices farthest apart
    ///   (each cone must stay below 2π, so 3 is the minimum).
    /// - Closed, χ < 0: one cone of 2πχ at vertex 0's farthest vertex.
    ///
    /// The cone placements are deliberately not guided by a cross field, so
    /// the area distortion e^{2u} is large, which is the point of the comparison.
    pub fn no_cones(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>) -> Self {
        let chi = topology(mesh).euler_characteristic;
        let total = 2.0 * PI * chi as f64;
        let mut target = VertexData::filled(mesh.vertex_count(), 0.0);
        let loops = mesh.boundary_loops();
        if !loops.is_empty() {
            let mut share = VertexData::filled(mesh.vertex_count(), 0.0);
            for h in loops.iter().flatten() {
                let l = 0.5 * lengths[mesh.edge(*h)];
                share[mesh.tail(*h)] += l;
                share[mesh.head(*h)] += l;
            }
            let perimeter = compensated_sum(share.as_slice().iter().copied());
            for v in mesh.vertices() {
                target[v] = total * share[v] / perimeter;
            }
        } else if chi > 0 {
            for v in farthest_vertices(mesh, lengths, 3, |_| true) {
                target[v] = total / 3.0;
            }
        } else if chi < 0 {
            for v in farthest_vertices(mesh, lengths, 1, |_| true) {
                target[v] = total;
            }
        }
        let mut targets = CurvatureTargets { target };
        targets.absorb_rounding(mesh);
        targets
    }

    /// Sets K̄ of the listed vertices (e.g. user-chosen cones). Gauss–Bonnet
    /// is the caller's to restore; [`Self::check`] verifies it.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a vertex out of range or a non-finite value.
    pub fn with_overrides(mut self, overrides: &[(VertexId, f64)]) -> Result<Self, Error> {
        for &(v, k) in overrides {
            if v.idx() >= self.target.len() || !k.is_finite() {
                return Err(Error::invalid_option("targets", format!("cannot set K̄ = {k} at vertex {v}")));
            }
            self.target[v] = k;
        }
        Ok(self)
    }

    /// |Σ_v K̄_v − 2πχ|, summed with compensation.
    pub fn gauss_bonnet_error(&self, mesh: &HalfedgeMesh) -> f64 {
        let chi = topology(mesh).euler_characteristic as f64;
        (compensated_sum(self.target.as_slice().iter().copied().chain([-2.0 * PI * chi]))).abs()
    }

    /// Checks that the targets can be reached: one per vertex, finite,
    /// cone angles positive (K̄ < 2π inside, < π on the boundary), and
    /// Gauss–Bonnet to `tolerance`.
    ///
    /// # Errors
    /// - [`Error::InvalidOption`] named `targets` for a wrong count, a
    ///   non-finite value or Gauss–Bonnet;
    /// - [`Error::ImpossibleCone`] for the first vertex whose cone angle is
    ///   ≤ 0 (a cross field of index ≥ 1 inside or ≥ ½ on the boundary).
    pub fn check(&self, mesh: &HalfedgeMesh, tolerance: f64) -> Result<(), Error> {
        if self.target.len() != mesh.vertex_count() {
            return Err(Error::invalid_option(
                "targets",
                format!("{} values for {} vertices", self.target.len(), mesh.vertex_count()),
            ));
        }
        for (v, &k) in self.target.iter() {
            if !k.is_finite() {
                return Err(Error::invalid_option("targets", format!("vertex {v}: K̄ = {k} is not finite")));
            }
            let boundary = mesh.is_boundary_vertex(v);
            let limit = if boundary { PI } else { 2.0 * PI };
            if !(k < limit) {
                return Err(Error::ImpossibleCone { vertex: v.0, target: k, boundary });
            }
        }
        let error = self.gauss_bonnet_error(mesh);
        if !(error <= tolerance) {
            return Err(Error::invalid_option(
                "targets",
                format!("Gauss–Bonnet violated: |Σ K̄ − 2πχ| = {error:.3e} > {tolerance:.1e}"),
            ));
        }
        Ok(())
    }

    /// Moves the rounding residue of Σ K̄ − 2πχ onto the vertex with the
    /// largest |K̄| so constructed targets satisfy Gauss–Bonnet to an ulp.
    fn absorb_rounding(&mut self, mesh: &HalfedgeMesh) {
        let chi = topology(mesh).euler_characteristic as f64;
        let residue = compensated_sum(self.target.as_slice().iter().copied().chain([-2.0 * PI * chi]));
        if let Some((v, _)) = self.target.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) {
            self.target[v] -= residue;
        }
    }
}

/// Stand-in cone placement with the shape of a cross field's output, for
/// tests and for runs before a field is available: quarter indices q with
/// Σ q = 4χ, every cone a ±1 (valence 3 or 5) placed at vertices farthest
/// apart (geodesic distance along edges).
/// - Closed: 4|χ| interior cones of sign χ (8 for a sphere, like a cube).
/// - With boundary and χ > 0: 4χ convex right-angle corners on the boundary.
/// - With boundary and χ < 0: 4|χ| interior valence-5 cones, straight boundary.
pub fn farthest_quarter_cones(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>) -> VertexData<i32> {
    let chi = topology(mesh).euler_characteristic;
    let mut quarters = VertexData::filled(mesh.vertex_count(), 0);
    let count = 4 * chi.unsigned_abs() as usize;
    let has_boundary = mesh.vertices().any(|v| mesh.is_boundary_vertex(v));
    let on_boundary = has_boundary && chi > 0;
    let cones = farthest_vertices(mesh, lengths, count, |v| mesh.is_boundary_vertex(v) == on_boundary);
    for v in cones {
        quarters[v] = chi.signum() as i32;
    }
    quarters
}

/// Lowers `distance` by Dijkstra from `source` along edges.
fn relax_from(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>, source: VertexId, distance: &mut VertexData<f64>) {
    distance[source] = 0.0;
    lower_along_edges(mesh, lengths, [source], distance);
}

/// Up to `count` distinct vertices among those `eligible`, each the farthest
/// (by edge-path distance) from the ones chosen before; the first is the
/// eligible vertex farthest from vertex 0. Deterministic. O(count · E log V).
pub fn farthest_vertices(
    mesh: &HalfedgeMesh,
    lengths: &EdgeData<f64>,
    count: usize,
    eligible: impl Fn(VertexId) -> bool,
) -> Vec<VertexId> {
    let mut chosen = Vec::with_capacity(count);
    if count == 0 || mesh.vertex_count() == 0 {
        return chosen;
    }
    let mut distance = VertexData::filled(mesh.vertex_count(), f64::INFINITY);
    relax_from(mesh, lengths, VertexId(0), &mut distance);
    while chosen.len() < count {
        let best = mesh
            .vertices()
            .filter(|&v| eligible(v) && !chosen.contains(&v))
            .max_by(|&a, &b| distance[a].total_cmp(&distance[b]).then(b.cmp(&a)));
        let Some(v) = best else { break };
        if chosen.is_empty() {
            // Vertex 0 only seeded the search; distances now count from the cones.
            distance = VertexData::filled(mesh.vertex_count(), f64::INFINITY);
        }
        chosen.push(v);
        relax_from(mesh, lengths, v, &mut distance);
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{shapes, SurfaceMesh};

    #[test]
    fn farthest_vertices_spread_over_the_square() {
        let mesh = SurfaceMesh::new(&shapes::square_grid(6)).unwrap();
        let lengths = mesh.edge_lengths();
        let chosen = farthest_vertices(&mesh, &lengths, 4, |_| true);
        assert_eq!(chosen.len(), 4);
        // The four picks are the four corners of the square (mutually farthest).
        let mut corners: Vec<[i32; 2]> = chosen
            .iter()
            .map(|&v| {
                let p = mesh.positions()[v];
                [p.x.round() as i32, p.y.round() as i32]
            })
            .collect();
        corners.sort();
        assert_eq!(corners, vec![[0, 0], [0, 1], [1, 0], [1, 1]]);
        for &v in &chosen {
            let p = mesh.positions()[v];
            assert!((p.x - p.x.round()).abs() < 1e-12 && (p.y - p.y.round()).abs() < 1e-12);
        }
        assert_eq!(chosen, farthest_vertices(&mesh, &lengths, 4, |_| true), "deterministic");
        // Fewer eligible vertices than asked: all of them, once each.
        assert_eq!(farthest_vertices(&mesh, &lengths, 10, |v| v.0 < 3).len(), 3);
    }

    #[test]
    fn no_cones_on_a_disk_puts_two_pi_on_the_boundary_by_length() {
        let mesh = SurfaceMesh::new(&shapes::square_grid(4)).unwrap();
        let targets = CurvatureTargets::no_cones(&mesh, &mesh.edge_lengths());
        assert!(targets.gauss_bonnet_error(&mesh) < 1e-13);
        let boundary: Vec<f64> =
            mesh.vertices().filter(|&v| mesh.is_boundary_vertex(v)).map(|v| targets.target[v]).collect();
        assert_eq!(boundary.len(), 16);
        // Uniform boundary spacing: every boundary vertex gets 2π/16.
        for k in boundary {
            assert!((k - 2.0 * PI / 16.0).abs() < 1e-12);
        }
        assert!(mesh.vertices().filter(|&v| !mesh.is_boundary_vertex(v)).all(|v| targets.target[v] == 0.0));
    }
}

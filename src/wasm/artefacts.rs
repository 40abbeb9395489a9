//! Every stage's result as flat arrays for drawing (paper §3.1–§3.5, one
//! picture per stage), built once per run and copied out by the getters.
//!
//! All per-vertex and per-face arrays refer to the *stage mesh*: the
//! remeshed components' triangle meshes one after the other (vertex ids of
//! component `k` are shifted by the vertex counts of components `0..k`):
//! stage 0's triangles, or with `retessellate: false` the input's own (for
//! a one-component input without small components, the input itself).
//!
//! | array | type | stride | stage |
//! |---|---|---|---|
//! | `inputPositions` | f32 | 3 per vertex | input |
//! | `inputTriangles` | u32 | 3 per face, counter-clockwise | input |
//! | `featureEdges` | u32 | 2 per edge (vertex ids) | 1 features (§3.1) |
//! | `corners` | u32 | 1 per corner vertex | 1 features |
//! | `crossGlyphs` | f32 | 12 per face: 2 segments × 2 endpoints × xyz | 2 cross field (§2.3) |
//! | `singularities` | u32 | 1 per singular vertex | 2 cross field |
//! | `singularityIndices` | i32 | 1 per singularity, in quarter turns (+1: valence 3) | 2 |
//! | `conformalFactor` | f32 | 1 per vertex: u, with l = e^{(u_i+u_j)/2} l̄ | 3 Ricci flow (§3.2) |
//! | `ricciResiduals`, `ricciTimesMs` | f64 | 1 per Newton iteration (paper Fig. 9) | 3 |
//! | `cutEdges` | u32 | 2 per cut edge | 4 cut graph (§3.3) |
//! | `layoutPositions` | f32 | 2 per cut-mesh vertex | 4 immersion (Fig. 4) |
//! | `layoutTriangles` | u32 | 3 per face (cut-mesh vertex ids), face order of `inputTriangles` | 4 |
//! | `uv` | f32 | 6 per face: u v of each corner of `inputTriangles` | 5 parameterization (§3.4) |
//! | `uvFeatureSegments` | f32 | 4 per segment: u0 v0 u1 v1 of a feature edge in one face | 5 |
//! | `cgRicciStart`, `cgZeroStart` (+ `TimesMs`) | f64 | 1 per CG iteration (Fig. 9) | 5 |
//! | `motorcyclePoints` | f32 | 3 per point | 6 motorcycle graph (§3.5, Fig. 5) |
//! | `motorcycleOffsets` | u32 | polylines + 1: line k is points `offsets[k]..offsets[k+1]` | 6 |
//! | `motorcycleEdges` | u32 | 2 per quad edge on a separatrix (output vertex ids) | 6 |
//! | `quadPatch` | u32 | 1 per quad of the output | 6 |
//! | `quadIrregular`, `quadIrregularValence` | u32 | 1 per irregular output vertex | 6 |
//! | `quadScaledJacobian` | f32 | 1 per quad of the output | 6 |
//!
//! f32 is what WebGL draws; the Newton and CG traces stay f64 because they
//! are plotted on a log scale down to 1e-12 and beyond.

use crate::features::Features;
use crate::field::{cross_directions, CrossField};
use crate::mesh::{face_areas, SurfaceMesh, Vec3};
use crate::param::cg::CgTrace;
use crate::param::Parameterization;
use crate::pipeline::ComponentStages;
use crate::quad::{scaled_jacobian, QuadMesh};
use crate::ricci::ConformalMetric;
use std::collections::HashMap;

/// Flat arrays of every stage that ran, concatenated over components.
#[derive(Debug, Default)]
pub(super) struct Artefacts {
    pub input_positions: Vec<f32>,
    pub input_triangles: Vec<u32>,
    pub feature_edges: Vec<u32>,
    pub corners: Vec<u32>,
    pub cross_glyphs: Vec<f32>,
    pub singularities: Vec<u32>,
    pub singularity_indices: Vec<i32>,
    pub conformal_factor: Vec<f32>,
    pub ricci_residuals: Vec<f64>,
    pub ricci_times_ms: Vec<f64>,
    pub cut_edges: Vec<u32>,
    pub layout_positions: Vec<f32>,
    pub layout_triangles: Vec<u32>,
    pub uv: Vec<f32>,
    pub uv_feature_segments: Vec<f32>,
    pub cg_ricci_start: Vec<f64>,
    pub cg_ricci_start_times_ms: Vec<f64>,
    pub cg_zero_start: Vec<f64>,
    pub cg_zero_start_times_ms: Vec<f64>,
    pub motorcycle_points: Vec<f32>,
    pub motorcycle_offsets: Vec<u32>,
    pub motorcycle_edges: Vec<u32>,
    pub patch_count: u32,
    pub quad_patch: Vec<u32>,
    pub quad_irregular: Vec<u32>,
    pub quad_irregular_valence: Vec<u32>,
    pub quad_scaled_jacobian: Vec<f32>,
    /// Vertices of the stage mesh so far: the shift of the next component.
    vertex_offset: u32,
    /// Cut-mesh vertices of the layouts so far.
    layout_offset: u32,
    /// Right edge of the layouts so far, so components sit side by side.
    layout_right: f64,
}

impl Artefacts {
    /// Every stage of a whole `remesh` run, plus the output's quad arrays.
    pub fn of_remesh(stages: &[ComponentStages], quad: &QuadMesh) -> Self {
        let mut out = Artefacts { motorcycle_offsets: vec![0], ..Self::default() };
        for c in stages {
            let offset = out.vertex_offset;
            out.push_input(&c.mesh, &c.features);
            out.push_field(&c.mesh, &c.field, offset);
            out.push_metric(&c.metric);
            out.push_param(&c.mesh, &c.features, &c.param, offset);
            out.push_motorcycle(c);
        }
        out.push_quad_quality(quad);
        out
    }

    /// Stages 1–2 on one mesh (the `crossField` export).
    pub fn of_field(mesh: &SurfaceMesh, features: &Features, field: &CrossField) -> Self {
        let mut out = Artefacts { motorcycle_offsets: vec![0], ..Self::default() };
        out.push_input(mesh, features);
        out.push_field(mesh, field, 0);
        out
    }

    /// Stages 1–3 on one mesh (the `ricciFlow` export).
    pub fn of_ricci(mesh: &SurfaceMesh, features: &Features, field: &CrossField, metric: &ConformalMetric) -> Self {
        let mut out = Self::of_field(mesh, features, field);
        out.push_metric(metric);
        out
    }

    /// The triangles, features and corners; advances the vertex offset.
    fn push_input(&mut self, mesh: &SurfaceMesh, features: &Features) {
        let shift = self.vertex_offset;
        for (_, p) in mesh.positions().iter() {
            self.input_positions.extend([p.x as f32, p.y as f32, p.z as f32]);
        }
        // Corner order of `face_halfedges` (tails), the order `uv` uses too.
        for f in mesh.faces() {
            self.input_triangles.extend(mesh.face_halfedges(f).map(|h| mesh.tail(h).0 + shift));
        }
        for &e in &features.edges {
            self.feature_edges.extend(mesh.edge_vertices(e).map(|v| v.0 + shift));
        }
        self.corners.extend(features.corners.iter().map(|v| v.0 + shift));
        self.vertex_offset += mesh.vertex_count() as u32;
    }

    /// Two segments per face along the cross's axes, and the singularities.
    fn push_field(&mut self, mesh: &SurfaceMesh, field: &CrossField, shift: u32) {
        let directions = cross_directions(mesh, field);
        let normals = mesh.face_normals();
        let areas = face_areas(mesh.connectivity(), &mesh.edge_lengths());
        for f in mesh.faces() {
            let c = mesh.face_vertices(f).iter().map(|&v| mesh.positions()[v]).sum::<Vec3>() / 3.0;
            // Half-length ≈ a third of the face's size, so glyphs of
            // neighbouring faces do not touch.
            let half = 0.35 * (2.0 * areas[f]).sqrt();
            let d = directions[f] * half;
            let d2 = normals[f].normalize().cross(&d);
            for axis in [d, d2] {
                for p in [c - axis, c + axis] {
                    self.cross_glyphs.extend([p.x as f32, p.y as f32, p.z as f32]);
                }
            }
        }
        for s in &field.singularities {
            self.singularities.push(s.vertex.0 + shift);
            self.singularity_indices.push(s.index_quarters);
        }
    }

    /// The conformal factor per vertex and the Newton residual history.
    fn push_metric(&mut self, metric: &ConformalMetric) {
        self.conformal_factor.extend(metric.u.as_slice().iter().map(|&u| u as f32));
        // Several components: their histories one after the other.
        self.ricci_residuals.extend(&metric.diagnostics.residuals);
        self.ricci_times_ms.extend(&metric.diagnostics.times_ms);
    }

    /// Cut graph, flat layout, uv per corner, feature segments in uv, CG traces.
    fn push_param(&mut self, mesh: &SurfaceMesh, features: &Features, p: &Parameterization, shift: u32) {
        for e in p.cut.edges() {
            self.cut_edges.extend(mesh.edge_vertices(e).map(|v| v.0 + shift));
        }
        // Components side by side in the plane, a small gap apart.
        let (min_x, max_x) = p.layout.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| (a.min(q[0]), b.max(q[0])));
        let dx = if self.layout_positions.is_empty() || !min_x.is_finite() {
            0.0
        } else {
            self.layout_right + 0.05 * (max_x - min_x) - min_x
        };
        for q in &p.layout {
            self.layout_positions.extend([(q[0] + dx) as f32, q[1] as f32]);
        }
        if max_x.is_finite() {
            self.layout_right = self.layout_right.max(max_x + dx);
        }
        let layout_shift = self.layout_offset;
        for f in mesh.faces() {
            let corners = mesh.face_halfedges(f);
            self.layout_triangles.extend(corners.map(|h| p.cut_mesh.corner_vertex[h] + layout_shift));
            for h in corners {
                self.uv.extend(p.uv[h].map(|x| x as f32));
            }
        }
        self.layout_offset += p.layout.len() as u32;
        // A feature edge seen from each face it borders: its endpoints' uv
        // in that face (the uv of a corner is at its halfedge's tail).
        for &e in &features.edges {
            let h = mesh.edge_halfedge(e);
            for h in [h, mesh.twin(h)] {
                if mesh.is_boundary_halfedge(h) {
                    continue;
                }
                let (a, b) = (p.uv[h], p.uv[mesh.next(h)]);
                self.uv_feature_segments.extend([a[0], a[1], b[0], b[1]].map(|x| x as f32));
            }
        }
        if let Some(cg) = &p.diagnostics.cg {
            push_trace(&mut self.cg_ricci_start, &mut self.cg_ricci_start_times_ms, &cg.ricci_start);
            push_trace(&mut self.cg_zero_start, &mut self.cg_zero_start_times_ms, &cg.zero_start);
        }
    }

    /// Separatrix polylines and the patch of every quad.
    fn push_motorcycle(&mut self, c: &ComponentStages) {
        for line in &c.motorcycle.polylines {
            for q in line {
                self.motorcycle_points.extend(q.map(|x| x as f32));
            }
            self.motorcycle_offsets.push((self.motorcycle_points.len() / 3) as u32);
        }
        let offset = c.quad_vertex_offset as u32;
        for s in &c.motorcycle.separatrices {
            for pair in s.vertices.windows(2) {
                self.motorcycle_edges.extend([pair[0] + offset, pair[1] + offset]);
            }
        }
        let shift = self.patch_count;
        self.quad_patch.extend(c.motorcycle.patch_of_quad.iter().map(|&k| k + shift));
        self.patch_count += c.motorcycle.patch_count as u32;
    }

    /// Irregular vertices and per-quad scaled Jacobian of the merged output.
    fn push_quad_quality(&mut self, quad: &QuadMesh) {
        for q in &quad.quads {
            let p = q.map(|i| {
                let x = quad.positions[i as usize];
                Vec3::new(x[0], x[1], x[2])
            });
            self.quad_scaled_jacobian.push(scaled_jacobian(&p) as f32);
        }
        for (v, valence) in irregular_vertices(quad) {
            self.quad_irregular.push(v);
            self.quad_irregular_valence.push(valence);
        }
    }
}

fn push_trace(residuals: &mut Vec<f64>, times: &mut Vec<f64>, trace: &CgTrace) {
    residuals.extend(&trace.residuals);
    times.extend(&trace.times_ms);
}

/// Vertices whose face count is not that of a regular grid: 4 inside, 2 on
/// the boundary (a vertex is on the boundary when one of its edges has a
/// single face). Sorted by vertex id.
fn irregular_vertices(quad: &QuadMesh) -> Vec<(u32, u32)> {
    let mut valence = vec![0u32; quad.positions.len()];
    let mut edge_faces: HashMap<(u32, u32), u32> = HashMap::new();
    for face in quad.faces() {
        for (k, &a) in face.iter().enumerate() {
            valence[a as usize] += 1;
            let b = face[(k + 1) % face.len()];
            *edge_faces.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut boundary = vec![false; quad.positions.len()];
    for (&(a, b), &count) in &edge_faces {
        if count == 1 {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
        }
    }
    (0..quad.positions.len())
        .filter(|&v| valence[v] > 0 && valence[v] != if boundary[v] { 2 } else { 4 })
        .map(|v| (v as u32, valence[v]))
        .collect()
}

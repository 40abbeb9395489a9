//! Stage 2 — the feature-aligned 4-RoSy cross field and its singularities
//! (paper §2.3, Def. 2.5–2.6; §3.2: the singularities and their indices are
//! the cone targets of the Ricci flow, K̄_v = q_v·π/2).
//!
//! One cross per face, stored as an angle θ_f in the face's tangent frame
//! ([`face_frames`]: e1 along `face_halfedge(f)`, e2 = n × e1); its four
//! directions are θ_f + kπ/2. The field is computed in the power
//! representation z_f = e^{4iθ_f}, where smoothness is the quadratic energy
//!
//!   E(z) = Σ_{interior e = (f, g)} w_e |z_g − e^{4iρ_e} z_f|²,  w_e = |e|² / (A_f + A_g)
//!
//! (Ray et al. 2008, "N-symmetry direction field design"; Knöppel, Crane,
//! Pinkall, Schröder 2013, "Globally optimal direction fields"), with ρ_e the
//! discrete Levi-Civita transport ([`transport_angles`]). w_e is the ratio of
//! the edge length to the distance between the two face centroids, up to a
//! constant factor 2/3 (the face-based Dirichlet weight).
//!
//! - **Alignment** (hard): every face on a feature or boundary edge is fixed
//!   to that edge's direction; a face with two feature edges takes a cross
//!   compatible with both when they are within 20° of orthogonal, else the
//!   longer edge's. The other faces minimize E with those fixed.
//! - **No features**: the globally smoothest field, the eigenvector of the
//!   connection Laplacian with the smallest eigenvalue (inverse iteration).
//! - **Curvature alignment** (optional, [`FieldOptions::curvature_alignment`]
//!   = λ > 0): adds λ Σ_f (A_f / Ā) |z_f − c_f|², c_f the 4th power of the
//!   principal directions scaled by the anisotropy |κ1 − κ2|.
//! - **Orientation strokes** (optional, [`FieldOptions::strokes`]): polylines
//!   near the surface; each face a stroke crosses gets the stroke's tangent
//!   as a target t̂_f ([`strokes`]), and the solve adds
//!   λ_s Σ_{stroked f} (A_f / Ā) |z_f − t̂_f|², λ_s = [`FieldOptions::stroke_weight`].
//!   Both soft terms are one list of per-face targets with weights
//!   ([`solve`]); faces fixed to a feature keep their hard constraint.
//! - **Matchings and indices**: period jumps p_e and vertex indices q_v in
//!   integer quarters, so that Σ q_v = 4χ holds exactly ([`index`] docs).
//!   The matching is the rounded field rotation, except across one feature
//!   edge of every sector that would otherwise collapse to an angle of zero
//!   in the parameterization ([`sectors`]), and across the spokes of a
//!   vertex whose cone angle 2π − q_v·π/2 (boundary: π − q_v·π/2) would not
//!   be positive, which spreads its index onto its one-ring ([`cones`]), and
//!   across the edge between an interior cone and a feature vertex of
//!   opposite index beside it, which joins the pair ([`cones`]); the
//!   parameterization takes the matchings from here.
//!
//! Invariants of [`CrossField`] (checked by [`CrossField::validate`]):
//! p_e ∈ {0,1,2,3} and 0 on boundary edges; Σ_v q_v = 4χ; every cone angle
//! positive (q_v ≤ 3 inside, q_v ≤ 1 on the boundary); `singularities`
//! lists exactly the vertices with q_v ≠ 0, in id order; θ_f ∈ (−π/4, π/4].
//!
//! ```
//! use ricciquad::mesh::{IndexedMesh, SurfaceMesh};
//! use ricciquad::features::{detect_features, FeatureOptions};
//! use ricciquad::field::{compute_cross_field, FieldOptions};
//! // A tetrahedron: every edge is sharp, so every face is fixed to a feature edge.
//! let tet = IndexedMesh {
//!     positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
//!     triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
//! };
//! let mesh = SurfaceMesh::new(&tet).unwrap();
//! let features = detect_features(&mesh, &FeatureOptions::default()).unwrap();
//! let field = compute_cross_field(&mesh, &features, &FieldOptions::default()).unwrap();
//! // Poincaré–Hopf: the indices add up to χ = 2, i.e. 8 quarters.
//! assert_eq!(field.vertex_index.as_slice().iter().sum::<i32>(), 8);
//! field.validate(&mesh).unwrap();
//! ```

mod cones;
mod constraints;
mod curvature;
mod frames;
mod index;
mod sectors;
mod solve;
mod strokes;

pub use frames::{face_frames, halfedge_angles, transport_angles};
pub use strokes::{check_strokes, parse_strokes, OFF_SURFACE_FRACTION};
// The JS options check the strokes' shapes before the mesh is loaded.
#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
pub(crate) use strokes::check_shapes as check_stroke_shapes;

use crate::error::Error;
use crate::features::Features;
use crate::mesh::{face_areas, EdgeData, FaceData, SurfaceMesh, Vec3, VertexData, VertexId};
use frames::wrap_quarter;
use nalgebra::Complex;
use serde::Serialize;

/// How the cross field is computed.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct FieldOptions {
    /// Weight λ of the principal-curvature alignment term, relative to the
    /// smoothness energy. Default 0 (off); valid range [0, ∞). Values around
    /// 0.1–1 follow the curvature on organic models.
    pub curvature_alignment: f64,
    /// Maximum inverse-iteration steps for the smoothest field of a surface
    /// part without features. Default 100; must be at least 1.
    pub max_eigen_iterations: usize,
    /// Orientation strokes: polylines in space (model units) near the
    /// surface, at least 2 points each, that the field should follow
    /// ([`strokes`]). Default none. A point farther than
    /// [`OFF_SURFACE_FRACTION`] of the bounding-box diagonal from the mesh
    /// is skipped here (it may be near another component); [`check_strokes`]
    /// rejects it for the whole input.
    pub strokes: Vec<Vec<[f64; 3]>>,
    /// Weight λ_s of the stroke alignment term, relative to the smoothness
    /// energy. Default [`Self::DEFAULT_STROKE_WEIGHT`]; valid range [0, ∞).
    pub stroke_weight: f64,
}

impl FieldOptions {
    /// Default [`Self::stroke_weight`]: 10. Measured (`tests/strokes.rs`):
    /// a stroke along the diagonal of a cube face, 45° from the edges the
    /// field is fixed to, turns the crosses near it (median 45° → 0°) from
    /// λ_s = 3 on, not at 1; 10 keeps a margin while the term stays soft
    /// (hand-drawn jitter is smoothed, not pinned). On a great circle of a
    /// sphere, which transport does not fight, any λ_s ≥ 0.1 follows within
    /// 0.1°. The term grows against the smoothness as the mesh is refined
    /// (more stroked faces per unit length), so a coarse mesh is the worst case.
    pub const DEFAULT_STROKE_WEIGHT: f64 = 10.0;

    /// The defaults: no curvature alignment, 100 inverse-iteration steps, no strokes.
    pub const DEFAULT: FieldOptions = FieldOptions {
        curvature_alignment: 0.0,
        max_eigen_iterations: 100,
        strokes: Vec::new(),
        stroke_weight: Self::DEFAULT_STROKE_WEIGHT,
    };

    /// Sets [`Self::curvature_alignment`].
    pub fn with_curvature_alignment(mut self, weight: f64) -> Self {
        self.curvature_alignment = weight;
        self
    }
    /// Sets [`Self::max_eigen_iterations`].
    pub fn with_max_eigen_iterations(mut self, iterations: usize) -> Self {
        self.max_eigen_iterations = iterations;
        self
    }
    /// Sets [`Self::strokes`].
    pub fn with_strokes(mut self, strokes: Vec<Vec<[f64; 3]>>) -> Self {
        self.strokes = strokes;
        self
    }
    /// Sets [`Self::stroke_weight`].
    pub fn with_stroke_weight(mut self, weight: f64) -> Self {
        self.stroke_weight = weight;
        self
    }
}

impl Default for FieldOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A vertex where the field is singular.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Singularity {
    pub vertex: VertexId,
    /// Index in quarters: +1 for a valence-3 (interior) singularity, −1 for valence 5.
    pub index_quarters: i32,
}

/// A 4-RoSy cross field on the faces of a mesh; see the [module docs](self).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CrossField {
    /// Per face: angle θ_f ∈ (−π/4, π/4] of one of the four cross directions,
    /// in the face's tangent frame (e1 = unit vector along face_halfedge(f),
    /// e2 = n × e1); the directions are θ_f + kπ/2.
    pub angle: FaceData<f64>,
    /// Per edge: period jump p_e ∈ {0,1,2,3} for crossing from
    /// f = face(edge_halfedge(e)) to g = face(twin(edge_halfedge(e))):
    /// θ_g ≈ θ_f + ρ_e + p_e·π/2 (mod 2π), with ρ_e = [`transport_angles`];
    /// equivalently direction k of f, transported to g, is direction
    /// (k − p_e) mod 4 of g. 0 on boundary edges.
    pub period_jump: EdgeData<u8>,
    /// Per vertex: index in quarter units. Interior: 4·index (valence-3
    /// singularity +1, valence-5 −1). Boundary: q_v = 2 − n_v with n_v the
    /// number of quad corners the field puts at v (straight boundary 0,
    /// convex 90° corner +1, concave 270° corner −1). Σ_v q_v = 4χ exactly.
    pub vertex_index: VertexData<i32>,
    /// Vertices with non-zero `vertex_index`, in id order.
    pub singularities: Vec<Singularity>,
    /// The smoothness energy Σ w_e |u_g − e^{4iρ_e} u_f|² of the unit power
    /// field u_f = e^{4iθ_f} (the curvature and stroke terms excluded).
    pub energy: f64,
    /// Feature sectors narrower than 45° that the field crossed without
    /// turning, opened to a quarter turn by one matching each ([`sectors`]).
    pub opened_sectors: usize,
    /// Vertices whose cone angle would not have been positive, their index
    /// spread onto their one-ring ([`cones`]).
    pub spread_cones: usize,
    /// Interior cones one edge from a feature vertex of opposite index,
    /// joined to it by one matching each ([`cones`]).
    pub cancelled_dipoles: usize,
}

/// One singularity in the summary: index as a fraction (±0.25, …).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SingularityRecord {
    pub vertex: u32,
    pub index: f64,
}

/// What `ricciquad field` prints (without the timing), and the JSON the
/// JavaScript API returns next to the glyphs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldSummary {
    pub singularities: Vec<SingularityRecord>,
    /// Σ indices (= χ).
    pub index_sum: f64,
    /// Singularities of index +1/4.
    pub valence3: usize,
    /// Singularities of index −1/4.
    pub valence5: usize,
    /// Singularities of any other index.
    pub other: usize,
    pub energy: f64,
    /// Collapsed feature sectors opened ([`CrossField::opened_sectors`]).
    pub opened_sectors: usize,
    /// Impossible cones spread onto their one-ring ([`CrossField::spread_cones`]).
    pub spread_cones: usize,
    /// Cones joined to a feature vertex beside them ([`CrossField::cancelled_dipoles`]).
    pub cancelled_dipoles: usize,
}

/// Computes the feature-aligned smooth cross field of `mesh`; see the
/// [module docs](self) for the method.
///
/// # Errors
/// [`Error::InvalidOption`] for a negative or non-finite curvature or stroke
/// weight, zero iterations, a stroke of fewer than 2 points or with a
/// non-finite coordinate, or `features` not made for this mesh; [`Error::Linear`] if
/// the solve fails; [`Error::ImpossibleCone`] for a vertex whose index no
/// spread can make possible (`cones::impossible_cone_left`);
/// [`Error::Internal`] if the result breaks an invariant.
pub fn compute_cross_field(
    mesh: &SurfaceMesh,
    features: &Features,
    options: &FieldOptions,
) -> Result<CrossField, Error> {
    let lambda = options.curvature_alignment;
    if !(lambda >= 0.0 && lambda.is_finite()) {
        return Err(Error::invalid_option("curvature_alignment", "must be a finite number ≥ 0"));
    }
    if !(options.stroke_weight >= 0.0 && options.stroke_weight.is_finite()) {
        return Err(Error::invalid_option("stroke_weight", "must be a finite number ≥ 0"));
    }
    strokes::check_shapes(&options.strokes)?;
    if options.max_eigen_iterations == 0 {
        return Err(Error::invalid_option("max_eigen_iterations", "must be at least 1"));
    }
    if features.is_feature.len() != mesh.edge_count() {
        return Err(Error::invalid_option("features", "feature flags do not match the mesh's edges"));
    }
    let frames = face_frames(mesh);
    let angles = halfedge_angles(mesh, &frames);
    let transport = transport_angles(mesh, &angles);
    let lengths = mesh.edge_lengths();
    let areas = face_areas(mesh, &lengths);
    let mean_area = areas.as_slice().iter().sum::<f64>() / areas.len() as f64;
    let mass = areas.map(|a| a / mean_area);
    let weights = EdgeData::from_vec(
        mesh.edges()
            .map(|e| match mesh.edge_faces(e) {
                (Some(f), Some(g)) => lengths[e] * lengths[e] / (areas[f] + areas[g]),
                _ => 0.0,
            })
            .collect(),
    );
    let fixed = constraints::feature_constraints(mesh, features, &angles, &lengths);
    let mut soft = solve::SoftTargets::new(mesh.face_count());
    if lambda > 0.0 {
        let targets = curvature::curvature_targets(mesh, &frames, &transport);
        for f in mesh.faces() {
            soft.add(f, lambda * mass[f], targets[f]);
        }
    }
    if options.stroke_weight > 0.0 && !options.strokes.is_empty() {
        let targets = strokes::stroke_targets(mesh, &frames, &options.strokes);
        for (f, t) in targets.iter().filter_map(|(f, t)| t.map(|t| (f, t))) {
            soft.add(f, options.stroke_weight * mass[f], t);
        }
    }
    let problem = solve::PowerProblem {
        mesh,
        transport: &transport,
        weights: &weights,
        mass: &mass,
        fixed: &fixed,
        soft: &soft,
        max_iterations: options.max_eigen_iterations,
    };
    let z = solve::solve_power_field(&problem)?;
    // Fixed faces keep their exact angle; free ones take arg(z)/4.
    let angle = FaceData::from_vec(
        mesh.faces()
            .map(|f| match fixed[f] {
                Some(t) => t,
                None if z[f].norm() > 0.0 => wrap_quarter(z[f].arg() / 4.0),
                None => 0.0,
            })
            .collect(),
    );
    let mut matching = index::matchings(mesh, &transport, &angle);
    let opened_sectors = sectors::open_collapsed_sectors(mesh, features, &angles, &transport, &angle, &mut matching).len();
    let defects = frames::angle_defects_from_positions(mesh);
    let mut vertex_index = index::vertex_indices(mesh, &angles, &transport, &angle, &matching, &defects)?;
    let spread_input = cones::SpreadInput { mesh, features, transport: &transport, theta: &angle, defects: &defects };
    let spread_cones = cones::spread_impossible_cones(&spread_input, &mut matching, &mut vertex_index).len();
    let cancelled_dipoles = cones::cancel_dipoles_at_features(&spread_input, &mut matching, &mut vertex_index).len();
    cones::impossible_cone_left(mesh, &vertex_index)?;
    let period_jump = matching.map(|m| m.rem_euclid(4) as u8);
    let energy = unit_energy(mesh, &transport, &weights, &angle);
    let singularities = mesh
        .vertices()
        .filter(|&v| vertex_index[v] != 0)
        .map(|v| Singularity { vertex: v, index_quarters: vertex_index[v] })
        .collect();
    let field = CrossField { angle, period_jump, vertex_index, singularities, energy, opened_sectors, spread_cones, cancelled_dipoles };
    field.validate(mesh)?;
    Ok(field)
}

/// Σ w_e |e^{4iθ_g} − e^{4iρ_e} e^{4iθ_f}|² over interior edges.
fn unit_energy(mesh: &SurfaceMesh, transport: &EdgeData<f64>, weights: &EdgeData<f64>, angle: &FaceData<f64>) -> f64 {
    mesh.edges()
        .filter_map(|e| match mesh.edge_faces(e) {
            (Some(f), Some(g)) => {
                let d = Complex::from_polar(1.0, 4.0 * angle[g])
                    - Complex::from_polar(1.0, 4.0 * (angle[f] + transport[e]));
                Some(weights[e] * d.norm_sqr())
            }
            _ => None,
        })
        .sum()
}

impl CrossField {
    /// Checks the invariants listed in the [module docs](self).
    ///
    /// # Errors
    /// [`Error::Internal`] naming the first broken invariant.
    pub fn validate(&self, mesh: &SurfaceMesh) -> Result<(), Error> {
        let fail = |message: String| Err(Error::Internal { stage: "field", message });
        if self.angle.len() != mesh.face_count()
            || self.period_jump.len() != mesh.edge_count()
            || self.vertex_index.len() != mesh.vertex_count()
        {
            return fail("container sizes do not match the mesh".into());
        }
        if let Some((f, t)) =
            self.angle.iter().find(|(_, t)| !(t.is_finite() && t.abs() <= std::f64::consts::FRAC_PI_4 + 1e-12))
        {
            return fail(format!("face {f} has angle {t}, outside (−π/4, π/4]"));
        }
        for (e, &p) in self.period_jump.iter() {
            if p > 3 || (p != 0 && mesh.is_boundary_edge(e)) {
                return fail(format!("edge {e} has period jump {p}"));
            }
        }
        let chi = mesh.vertex_count() as i64 - mesh.edge_count() as i64 + mesh.face_count() as i64;
        let sum: i64 = self.vertex_index.as_slice().iter().map(|&q| q as i64).sum();
        if sum != 4 * chi {
            return fail(format!("indices sum to {sum} quarters, not 4χ = {}", 4 * chi));
        }
        if let Some(v) = cones::first_impossible_cone(mesh, &self.vertex_index) {
            return fail(format!("vertex {v} has index {} quarters, a cone angle ≤ 0", self.vertex_index[v]));
        }
        let expected: Vec<Singularity> = mesh
            .vertices()
            .filter(|&v| self.vertex_index[v] != 0)
            .map(|v| Singularity { vertex: v, index_quarters: self.vertex_index[v] })
            .collect();
        if expected != self.singularities {
            return fail("singularity list does not match the vertex indices".into());
        }
        Ok(())
    }

    /// The summary record (singularities, counts, energy).
    pub fn summary(&self) -> FieldSummary {
        let count = |q: i32| self.singularities.iter().filter(|s| s.index_quarters == q).count();
        let (valence3, valence5) = (count(1), count(-1));
        FieldSummary {
            singularities: self
                .singularities
                .iter()
                .map(|s| SingularityRecord { vertex: s.vertex.0, index: s.index_quarters as f64 / 4.0 })
                .collect(),
            index_sum: self.vertex_index.as_slice().iter().map(|&q| q as f64).sum::<f64>() / 4.0,
            valence3,
            valence5,
            other: self.singularities.len() - valence3 - valence5,
            energy: self.energy,
            opened_sectors: self.opened_sectors,
            spread_cones: self.spread_cones,
            cancelled_dipoles: self.cancelled_dipoles,
        }
    }
}

/// The unit 3D direction θ_f (the first of the four) of the cross on every
/// face, for drawing glyphs; the others are it rotated by kπ/2 about the normal.
pub fn cross_directions(mesh: &SurfaceMesh, field: &CrossField) -> FaceData<Vec3> {
    let frames = face_frames(mesh);
    FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let [e1, e2] = frames[f];
                let t = field.angle[f];
                e1 * t.cos() + e2 * t.sin()
            })
            .collect(),
    )
}

//! Stage 1 — feature detection: the sharp edges, boundary edges and corners
//! that the quad mesh must follow (paper §3.3, "feature and boundary structure").
//!
//! - A *feature edge* is a boundary edge or an edge whose dihedral angle
//!   exceeds [`FeatureOptions::angle_degrees`]; users may supply their own list
//!   instead of, or in addition to, the detected one.
//! - A *corner* is a vertex where the feature graph has valence ≠ 2, or where
//!   a feature curve turns by more than the same angle.
//! - A *feature curve* is a maximal chain of feature edges between corners
//!   (or a closed loop without any).
//!
//! Invariants of [`Features`]: every boundary edge is a feature edge; every
//! feature edge belongs to exactly one curve; each open curve starts and ends
//! at a corner and has no corner inside; closed curves contain no corner.
//!
//! ```
//! use ricciquad::mesh::{IndexedMesh, SurfaceMesh};
//! use ricciquad::features::{detect_features, FeatureOptions};
//! // A tetrahedron: every dihedral angle is ~109°, so all 6 edges are sharp
//! // and all 4 vertices (feature valence 3) are corners.
//! let tet = IndexedMesh {
//!     positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
//!     triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
//! };
//! let mesh = SurfaceMesh::new(&tet).unwrap();
//! let f = detect_features(&mesh, &FeatureOptions::default()).unwrap();
//! assert_eq!((f.edges.len(), f.corners.len(), f.curves.len()), (6, 4, 6));
//! ```

use crate::error::Error;
use crate::mesh::{dihedral_angles, EdgeData, EdgeId, SurfaceMesh, VertexData, VertexId};
use serde::Serialize;

/// A dropped short curve is also shorter than this fraction of √(surface area).
pub const SHORT_CURVE_FRACTION: f64 = 0.1;

/// How features are found.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct FeatureOptions {
    /// Dihedral angle (degrees, between face normals) above which an edge is
    /// sharp, and turning angle above which a curve vertex is a corner.
    /// Default 35; valid range (0, 180).
    pub angle_degrees: f64,
    /// Detected sharp curves with fewer edges than this that are also
    /// shorter than [`SHORT_CURVE_FRACTION`] of √(surface area) are
    /// dropped; boundary curves and curves with user edges are always
    /// kept, and so are the long edges of a coarse CAD part. Default 6: on
    /// scanned and organic meshes the dihedral test also fires on noise, in
    /// short runs of 1–5 edges, and every such curve pins the cross field and
    /// becomes a hard iso-line the integer grid cannot follow (measured on
    /// the shared meshes: the parameterization's folds drop from hundreds to
    /// a few). 0 keeps every curve.
    pub min_curve_edges: usize,
    /// User-supplied feature edges as vertex-index pairs (0-based).
    pub user_edges: Option<Vec<[u32; 2]>>,
    /// With `user_edges`: true replaces detected sharp edges, false adds to them.
    /// Boundary edges are features either way. Default false.
    pub replace_detected: bool,
    /// Edges (vertex-index pairs, 0-based) that are not features even when
    /// sharp or in `user_edges`: a session's removed edges
    /// ([`crate::pipeline::Session::edit_features`]). A boundary edge stays
    /// a feature. Default none.
    pub removed_edges: Vec<[u32; 2]>,
}

impl FeatureOptions {
    /// The defaults: 35°, curves of fewer than 6 edges dropped, no user edges.
    pub const DEFAULT: FeatureOptions =
        FeatureOptions {
            angle_degrees: 35.0,
            min_curve_edges: 6,
            user_edges: None,
            replace_detected: false,
            removed_edges: Vec::new(),
        };

    /// Sets [`Self::angle_degrees`].
    pub fn with_angle_degrees(mut self, degrees: f64) -> Self {
        self.angle_degrees = degrees;
        self
    }
    /// Sets [`Self::min_curve_edges`].
    pub fn with_min_curve_edges(mut self, edges: usize) -> Self {
        self.min_curve_edges = edges;
        self
    }
    /// Sets [`Self::user_edges`] and [`Self::replace_detected`].
    pub fn with_user_edges(mut self, edges: Vec<[u32; 2]>, replace_detected: bool) -> Self {
        self.user_edges = Some(edges);
        self.replace_detected = replace_detected;
        self
    }
    /// These options for a mesh whose vertices are renumbered (a component
    /// of the input, a mesh with collapsed edges): user (and removed) edge
    /// `[i, j]` becomes `[new_index(i), new_index(j)]`, and is left out where
    /// an end is not in that mesh or both ends became one vertex.
    pub fn renumbered(&self, new_index: impl Fn(u32) -> Option<u32>) -> FeatureOptions {
        let renumber = |edges: &[[u32; 2]]| -> Vec<[u32; 2]> {
            edges.iter().filter_map(|&[i, j]| Some([new_index(i)?, new_index(j)?])).filter(|[i, j]| i != j).collect()
        };
        FeatureOptions {
            user_edges: self.user_edges.as_deref().map(renumber),
            removed_edges: renumber(&self.removed_edges),
            ..self.clone()
        }
    }

    /// The user's and the removed edges: the edges whose ends a cleaning
    /// step must keep and that it must not flip, so that each is still an
    /// edge when the features are detected.
    pub fn edited_edges(&self) -> impl Iterator<Item = &[u32; 2]> {
        self.user_edges.iter().flatten().chain(&self.removed_edges)
    }
}

impl Default for FeatureOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A chain of feature edges.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FeatureCurve {
    /// The vertices in order; for a closed curve the first is not repeated.
    pub vertices: Vec<VertexId>,
    /// `edges[i]` joins `vertices[i]` and `vertices[i + 1]` (cyclically when closed).
    pub edges: Vec<EdgeId>,
    /// True for a loop with no corner.
    pub closed: bool,
    /// True when every edge lies on the mesh boundary.
    pub on_boundary: bool,
}

/// The feature structure of a mesh; see the [module docs](self) for its invariants.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Features {
    /// Per edge: is it a feature edge?
    pub is_feature: EdgeData<bool>,
    /// The feature edges, in increasing id order.
    pub edges: Vec<EdgeId>,
    /// The corners, in increasing id order.
    pub corners: Vec<VertexId>,
    /// The feature curves.
    pub curves: Vec<FeatureCurve>,
}

impl Features {
    /// True when `v` is a corner. O(log corners).
    pub fn is_corner(&self, v: VertexId) -> bool {
        self.corners.binary_search(&v).is_ok()
    }
}

/// Reads user feature edges: one `i j` pair of 0-based vertex indices per
/// line; blank lines and lines starting with `#` are skipped.
///
/// # Errors
/// [`Error::InvalidOption`] naming the line that is not two indices.
pub fn parse_feature_edges(text: &str) -> Result<Vec<[u32; 2]>, Error> {
    let mut edges = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        let parsed: Option<Vec<u32>> = fields.iter().map(|f| f.parse().ok()).collect();
        match parsed.as_deref() {
            Some(&[i, j]) => edges.push([i, j]),
            _ => {
                return Err(Error::invalid_option(
                    "features",
                    format!("line {}: expected two vertex indices \"i j\", found {line:?}", number + 1),
                ))
            }
        }
    }
    Ok(edges)
}

/// Finds the feature edges, corners and curves of `mesh`.
///
/// # Errors
/// [`Error::InvalidOption`] for an angle outside (0°, 180°);
/// [`Error::NotAnEdge`] for a user or removed edge that is not an edge of
/// the mesh.
pub fn detect_features(mesh: &SurfaceMesh, options: &FeatureOptions) -> Result<Features, Error> {
    if !(options.angle_degrees > 0.0 && options.angle_degrees < 180.0) {
        return Err(Error::invalid_option("feature_angle", "must be between 0 and 180 degrees"));
    }
    let threshold = options.angle_degrees.to_radians();
    let dihedral = dihedral_angles(mesh.connectivity(), &mesh.face_normals());
    let detect_sharp = options.user_edges.is_none() || !options.replace_detected;
    let mut is_sharp = EdgeData::from_vec(
        mesh.edges().map(|e| detect_sharp && !mesh.is_boundary_edge(e) && dihedral[e] > threshold).collect(),
    );
    let mut is_user = EdgeData::filled(mesh.edge_count(), false);
    let edge = |&[i, j]: &[u32; 2]| find_edge(mesh, i, j).ok_or(Error::NotAnEdge { vertices: [i, j] });
    for e in options.user_edges.iter().flatten().map(edge) {
        let e = e?;
        if !mesh.is_boundary_edge(e) {
            is_sharp[e] = true;
            is_user[e] = true;
        }
    }
    // After the user edges: a removed edge is no feature whoever added it.
    for e in options.removed_edges.iter().map(edge) {
        let e = e?;
        is_sharp[e] = false;
        is_user[e] = false;
    }
    let is_boundary = EdgeData::from_vec(mesh.edges().map(|e| mesh.is_boundary_edge(e)).collect());
    let mut is_feature = EdgeData::from_vec(mesh.edges().map(|e| is_sharp[e] || is_boundary[e]).collect());

    let (mut corners, mut curves) = trace_curves(mesh, &is_feature, threshold);
    if options.min_curve_edges > 0 {
        let lengths = mesh.edge_lengths();
        // √area, not the bounding box: invariant under rigid motions.
        let size = crate::mesh::face_areas(mesh.connectivity(), &lengths).as_slice().iter().sum::<f64>().sqrt();
        let short = |c: &FeatureCurve| {
            !c.on_boundary
                && c.edges.len() < options.min_curve_edges
                && c.edges.iter().map(|&e| lengths[e]).sum::<f64>() < SHORT_CURVE_FRACTION * size
                && !c.edges.iter().any(|&e| is_user[e])
        };
        if curves.iter().any(short) {
            for curve in curves.iter().filter(|c| short(c)) {
                for &e in &curve.edges {
                    is_feature[e] = false;
                }
            }
            (corners, curves) = trace_curves(mesh, &is_feature, threshold);
        }
    }
    let edges = mesh.edges().filter(|&e| is_feature[e]).collect();
    Ok(Features { is_feature, edges, corners, curves })
}

/// The edge joining vertices `i` and `j`, if any (and if both exist).
pub fn find_edge(mesh: &SurfaceMesh, i: u32, j: u32) -> Option<EdgeId> {
    if i as usize >= mesh.vertex_count() || j as usize >= mesh.vertex_count() {
        return None;
    }
    let (vi, vj) = (VertexId(i), VertexId(j));
    mesh.outgoing(vi).find(|&h| mesh.head(h) == vj).map(|h| mesh.edge(h))
}

/// The features of `mesh` given by its feature edges and corners (a mesh
/// re-tessellated with its features kept carries both over; nothing is
/// detected). Every vertex of feature valence other than 2 must be among
/// the corners for the invariants of [`Features`] to hold.
pub fn features_from_edges(mesh: &SurfaceMesh, is_feature: EdgeData<bool>, is_corner: &VertexData<bool>) -> Features {
    let (corners, curves) = curves_between(mesh, &is_feature, is_corner);
    let edges = mesh.edges().filter(|&e| is_feature[e]).collect();
    Features { is_feature, edges, corners, curves }
}

/// The sharp edges that are not feature edges: inside the surface, with a
/// dihedral angle over `angle_degrees`, and left out of `features` (short
/// curves dropped by [`FeatureOptions::min_curve_edges`], or detection
/// replaced by user edges). They are still creases of the surface: a stage
/// that moves vertices (the re-tessellation) must keep them as edges.
pub fn unfeatured_creases(mesh: &SurfaceMesh, features: &Features, angle_degrees: f64) -> EdgeData<bool> {
    let threshold = angle_degrees.to_radians();
    let dihedral = dihedral_angles(mesh.connectivity(), &mesh.face_normals());
    EdgeData::from_vec(
        mesh.edges().map(|e| !features.is_feature[e] && !mesh.is_boundary_edge(e) && dihedral[e] > threshold).collect(),
    )
}

/// Corners and curves of the graph of `is_feature` ∪ `creases`: the corners
/// of `features`, plus every vertex where that graph has valence ≠ 2, so
/// that each curve is all features or all creases. A crease does not get a
/// corner where it turns: short creases are often noisy (scans), and a
/// corner at each of their kinks would pin the input's vertices there.
pub fn curves_with_creases(mesh: &SurfaceMesh, features: &Features, creases: &EdgeData<bool>) -> Features {
    let is_sharp = EdgeData::from_vec(mesh.edges().map(|e| features.is_feature[e] || creases[e]).collect());
    let (traced, _) = trace_curves(mesh, &is_sharp, std::f64::consts::PI);
    let mut is_corner = VertexData::filled(mesh.vertex_count(), false);
    for &v in features.corners.iter().chain(&traced) {
        is_corner[v] = true;
    }
    features_from_edges(mesh, is_sharp, &is_corner)
}

/// Corners and curves of the feature graph given by `is_feature`.
fn trace_curves(mesh: &SurfaceMesh, is_feature: &EdgeData<bool>, turn_threshold: f64) -> (Vec<VertexId>, Vec<FeatureCurve>) {
    let valence: VertexData<usize> =
        VertexData::from_vec(mesh.vertices().map(|v| mesh.outgoing(v).filter(|&h| is_feature[mesh.edge(h)]).count()).collect());
    let positions = mesh.positions();
    let is_corner: VertexData<bool> = VertexData::from_vec(
        mesh.vertices()
            .map(|v| match valence[v] {
                0 => false,
                2 => {
                    let mut ends = mesh.outgoing(v).filter(|&h| is_feature[mesh.edge(h)]).map(|h| positions[mesh.head(h)]);
                    let (a, b) = (ends.next().unwrap_or(positions[v]), ends.next().unwrap_or(positions[v]));
                    let (incoming, outgoing) = (positions[v] - a, b - positions[v]);
                    let turn = incoming.cross(&outgoing).norm().atan2(incoming.dot(&outgoing));
                    turn > turn_threshold
                }
                _ => true,
            })
            .collect(),
    );
    curves_between(mesh, is_feature, &is_corner)
}

/// The corners flagged in `is_corner`, and the feature curves running between
/// them (plus the corner-free closed loops).
fn curves_between(mesh: &SurfaceMesh, is_feature: &EdgeData<bool>, is_corner: &VertexData<bool>) -> (Vec<VertexId>, Vec<FeatureCurve>) {
    let corners: Vec<VertexId> = mesh.vertices().filter(|&v| is_corner[v]).collect();

    let mut visited = EdgeData::filled(mesh.edge_count(), false);
    let mut curves = Vec::new();
    // Open curves: walk out of every corner along each unvisited feature edge.
    for &start in &corners {
        for h in mesh.outgoing(start) {
            if is_feature[mesh.edge(h)] && !visited[mesh.edge(h)] {
                curves.push(walk_curve(mesh, is_feature, is_corner, &mut visited, h));
            }
        }
    }
    // Closed curves: what is left consists of corner-free loops.
    for e in mesh.edges() {
        if is_feature[e] && !visited[e] {
            curves.push(walk_curve(mesh, is_feature, is_corner, &mut visited, mesh.edge_halfedge(e)));
        }
    }
    (corners, curves)
}

/// Follows feature edges from halfedge `first` until a corner or back to the start.
fn walk_curve(
    mesh: &SurfaceMesh,
    is_feature: &EdgeData<bool>,
    is_corner: &VertexData<bool>,
    visited: &mut EdgeData<bool>,
    first: crate::mesh::HalfedgeId,
) -> FeatureCurve {
    let start = mesh.tail(first);
    let mut vertices = vec![start];
    let mut edges = Vec::new();
    let mut h = first;
    loop {
        let e = mesh.edge(h);
        visited[e] = true;
        edges.push(e);
        let v = mesh.head(h);
        if v == start && !is_corner[v] {
            break; // closed loop
        }
        if is_corner[v] {
            vertices.push(v);
            break;
        }
        vertices.push(v);
        match mesh.outgoing(v).find(|&o| is_feature[mesh.edge(o)] && !visited[mesh.edge(o)]) {
            Some(o) => h = o,
            None => break, // the loop closed back onto its start through a visited edge
        }
    }
    let closed = !is_corner[start];
    let on_boundary = edges.iter().all(|&e| mesh.is_boundary_edge(e));
    FeatureCurve { vertices, edges, closed, on_boundary }
}

//! Stage 0 — feature-preserving isotropic re-tessellation: the input's
//! triangles rebuilt to well-shaped ones of about the quad edge length
//! before any later stage sees them.
//!
//! CAD exports come with needles (angles down to 1e-4°), fans of valence
//! 100+ on flat faces and caps on creases; every later stage (cross field,
//! Ricci flow, seamless map, extraction) is better conditioned on isotropic
//! triangles, which is how the robust quad remeshers make every file work
//! (QuadWild, Pietroni et al. 2021). This is the incremental remeshing of
//! Botsch & Kobbelt 2004 ("A remeshing approach to multiresolution
//! modeling", §3), repeated [`RetessOptions::iterations`] times:
//!
//! ```text
//! split edges longer than 4/3·h (each followed by Delaunay flips around it) ─►
//! collapse edges shorter than 4/5·h ─► flip toward valence 6 (4 on the
//! boundary) ─► tangential smoothing + projection
//! ```
//!
//! (stopping early when a round changes nothing)
//!
//! then Delaunay flips (each edge whose opposite angles sum over π) for the
//! angles. h is a sizing field ([`crate::sizing`]): the requested edge length,
//! shortened where the surface or a feature curve bends (chords within the
//! deviation budget) and where feature curves run close, graded.
//!
//! Feature curves and boundaries are constrained polylines, as in CGAL's
//! `isotropic_remeshing` with protected constraints: their edges are never
//! flipped, a curve vertex is only collapsed along its curve and moves
//! only along it (projected onto the input curve's segments), and on a
//! feature curve only while the input curve between its neighbours stays
//! within the deviation budget of the new chords ([`InputCurve`]: the
//! kinks of a coarsely faceted rim stay), corners never move. Every other
//! vertex stays on the input surface *within its patch* (the region
//! between feature curves it started in: projecting onto the nearest input
//! face could jump across a crease).
//!
//! Guarantees of [`Retessellation`], checked in `tests/retess.rs`: the
//! same topology (one component in, one out, the genus and boundary loops
//! of the input: every collapse passes the link condition); every input
//! corner a vertex and every input feature curve a chain of feature edges
//! between the same corners; every vertex on the input surface. The
//! report gives the triangle counts and smallest angles before and after,
//! the small-angle triangles that are and are not exempt
//! ([`SmallAngleCounts`]), and the two-sided Hausdorff distance to the
//! input: the quality report's dense measure, found with an early break
//! (`deviation.rs`).

mod deviation;
mod dynamic;

use crate::clock::Stopwatch;
use crate::error::Error;
use crate::features::{curves_with_creases, features_from_edges, unfeatured_creases, Features};
use crate::mesh::{EdgeData, FaceData, IndexedMesh, SurfaceMesh, Vec3, VertexData, VertexId};
use crate::quad::PrimitiveGrid;
use crate::sizing::{input_sizes, SizingRule};
use dynamic::{edge_key, Constraint, DynamicMesh};
use serde::Serialize;
use std::collections::HashMap;

/// How to re-tessellate.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct RetessOptions {
    /// Target edge length where nothing asks for shorter ones (absolute).
    pub edge_length: f64,
    /// Largest distance the triangles may stray from the input, as a
    /// fraction of the bounding-box diagonal. Default 0.001.
    pub max_deviation: f64,
    /// Rounds of split / collapse / flip / smooth. Default 6.
    pub iterations: usize,
    /// Dihedral angle (degrees) above which an input edge is a crease that
    /// is kept like a feature curve even when it is not a feature edge
    /// (see [`crate::features::unfeatured_creases`]). Default 35, the
    /// feature detection's default; the pipeline passes the angle the
    /// features were detected with.
    pub crease_degrees: f64,
}

impl RetessOptions {
    /// The defaults for a target edge length.
    pub fn with_edge_length(edge_length: f64) -> Self {
        RetessOptions { edge_length, max_deviation: 0.001, iterations: 6, crease_degrees: 35.0 }
    }

    /// Sets [`Self::crease_degrees`].
    pub fn with_crease_degrees(mut self, degrees: f64) -> Self {
        self.crease_degrees = degrees;
        self
    }
}

/// What the re-tessellation did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RetessReport {
    pub triangles_before: usize,
    pub triangles_after: usize,
    /// Smallest triangle angle in degrees.
    pub min_angle_before: f64,
    pub min_angle_after: f64,
    /// Triangles with an angle under [`SMALL_ANGLE_DEGREES`] afterwards,
    /// not counting the exempt ones: the stage's shortfall
    /// ([`SmallAngleCounts::non_exempt`]).
    pub small_angle_triangles: usize,
    /// Triangles whose every angle under [`SMALL_ANGLE_DEGREES`] lies at a
    /// corner between two feature curves meeting at that smaller angle,
    /// which the targets allow ([`SmallAngleCounts::exempt`]).
    pub exempt_small_angle_triangles: usize,
    /// Boundary spikes given an interior edge ([`open_boundary_spikes`]).
    pub opened_spikes: usize,
    /// The target edge length it ran with.
    pub edge_length: f64,
    /// Two-sided Hausdorff distance to the input, relative to its diagonal.
    pub hausdorff: f64,
    pub ms: f64,
}

/// The smallest triangle angle the stage aims at.
pub const SMALL_ANGLE_DEGREES: f64 = 20.0;

/// The re-tessellated mesh and its features.
#[derive(Clone, Debug)]
pub struct Retessellation {
    pub mesh: SurfaceMesh,
    pub features: Features,
    pub report: RetessReport,
}

/// Re-tessellates `mesh` (one connected component) keeping `features`; see
/// the [module docs](self).
///
/// # Errors
/// [`Error::InvalidOption`] for a non-positive or non-finite edge length;
/// [`Error::Internal`] if the result is not a valid mesh (a bug).
pub fn retessellate(mesh: &SurfaceMesh, features: &Features, options: &RetessOptions) -> Result<Retessellation, Error> {
    let clock = Stopwatch::start();
    if !(options.edge_length > 0.0 && options.edge_length.is_finite()) {
        return Err(Error::invalid_option("edge_length", format!("must be positive, got {}", options.edge_length)));
    }
    if !(options.crease_degrees > 0.0 && options.crease_degrees < 180.0) {
        return Err(Error::invalid_option("crease_degrees", format!("must be between 0 and 180, got {}", options.crease_degrees)));
    }
    let deviation = options.max_deviation * mesh.bbox_diagonal();
    // Every crease is a constrained curve, features or not: a crease left
    // free would be cut across by flips and by vertices sliding over it and
    // come out as a zigzag of folded triangles with spurious curvature.
    let creases = unfeatured_creases(mesh, features, options.crease_degrees);
    let protected = curves_with_creases(mesh, features, &creases);
    let is_feature_curve: Vec<bool> = protected.curves.iter().map(|c| c.edges.iter().all(|&e| features.is_feature[e])).collect();
    // Chords aim a little inside the budget: smoothing moves vertices after the sizes are read.
    let sizes = input_sizes(mesh, &protected, &SizingRule::triangles(options.edge_length, 0.8 * deviation));
    let surface = InputSurface::new(mesh, &protected, sizes);
    let mut dynamic = surface.dynamic_mesh(mesh, &protected);
    for _ in 0..options.iterations {
        let splits = split_long_edges(&mut dynamic, &surface, deviation);
        let collapses = collapse_short_edges(&mut dynamic, &surface, deviation);
        let flips = equalize_valences(&mut dynamic, deviation);
        let moves = smooth(&mut dynamic, &surface, deviation);
        // A round that changed nothing leaves the next one nothing to do.
        if splits + collapses + flips + moves == 0 {
            break;
        }
    }
    delaunay_flips(&mut dynamic, deviation);
    let opened_spikes = open_boundary_spikes(&mut dynamic, &surface);

    let (positions, triangles, old_index) = dynamic.compact();
    let indexed = IndexedMesh { positions: positions.iter().map(|p| [p.x, p.y, p.z]).collect(), triangles };
    let out = SurfaceMesh::new(&indexed)
        .map_err(|e| Error::Internal { stage: "retessellation", message: format!("the result is not a valid mesh: {e}") })?;
    let is_feature = EdgeData::from_vec(
        out.edges()
            .map(|e| {
                let [a, b] = out.edge_vertices(e).map(|v| old_index[v.idx()]);
                dynamic.curve_edges.get(&edge_key(a, b)).is_some_and(|&c| is_feature_curve[c as usize])
            })
            .collect(),
    );
    let is_corner = VertexData::from_vec(
        // Crease ends are fixed like corners but are no corners of the features.
        out.vertices()
            .map(|v| {
                let old = old_index[v.idx()];
                (old as usize) < mesh.vertex_count() && features.is_corner(VertexId(old))
            })
            .collect(),
    );
    let out_features = features_from_edges(&out, is_feature, &is_corner);

    let hausdorff = deviation::hausdorff(&out, mesh, &surface.faces) / mesh.bbox_diagonal();
    let small_angles = small_angle_counts(&out, &out_features);
    let report = RetessReport {
        triangles_before: mesh.face_count(),
        triangles_after: out.face_count(),
        min_angle_before: min_angle_degrees(mesh),
        min_angle_after: min_angle_degrees(&out),
        small_angle_triangles: small_angles.non_exempt,
        exempt_small_angle_triangles: small_angles.exempt,
        opened_spikes,
        edge_length: options.edge_length,
        hausdorff,
        ms: clock.elapsed_ms(),
    };
    Ok(Retessellation { mesh: out, features: out_features, report })
}

/// The smallest corner angle of `mesh`, in degrees.
pub fn min_angle_degrees(mesh: &SurfaceMesh) -> f64 {
    mesh.faces().map(|f| triangle_min_angle(&mesh.face_vertices(f).map(|v| mesh.positions()[v]))).fold(180.0, f64::min)
}

/// Triangles of `mesh` with an angle under [`SMALL_ANGLE_DEGREES`], except
/// where that angle lies at a corner between two feature edges of
/// different curves (two curves meeting at a smaller angle leave no room).
pub fn small_angle_triangles(mesh: &SurfaceMesh, features: &Features) -> usize {
    small_angle_counts(mesh, features).non_exempt
}

/// The triangles with an angle under [`SMALL_ANGLE_DEGREES`], in two counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallAngleCounts {
    /// Those with a small angle anywhere but at a corner between two
    /// feature edges: the ones the stage should not leave.
    pub non_exempt: usize,
    /// Those whose every small angle lies at a corner between two feature
    /// edges: two feature curves meet there at that angle, and no
    /// triangulation that keeps both curves can do better.
    pub exempt: usize,
}

/// Counts the small-angle triangles of `mesh`; see [`SmallAngleCounts`].
pub fn small_angle_counts(mesh: &SurfaceMesh, features: &Features) -> SmallAngleCounts {
    let positions = mesh.positions();
    let is_feature = |a: VertexId, b: VertexId| crate::features::find_edge(mesh, a.0, b.0).is_some_and(|e| features.is_feature[e]);
    let mut counts = SmallAngleCounts { non_exempt: 0, exempt: 0 };
    for f in mesh.faces() {
        let v = mesh.face_vertices(f);
        let (mut small, mut exempt) = (false, true);
        for i in 0..3 {
            let (p, q, r) = (v[i], v[(i + 1) % 3], v[(i + 2) % 3]);
            if corner_angle(&positions[p], &positions[q], &positions[r]).to_degrees() < SMALL_ANGLE_DEGREES {
                small = true;
                exempt &= features.is_corner(p) && is_feature(p, q) && is_feature(p, r);
            }
        }
        match (small, exempt) {
            (true, true) => counts.exempt += 1,
            (true, false) => counts.non_exempt += 1,
            _ => {}
        }
    }
    counts
}

/// The angle at `p` of triangle `p q r`.
fn corner_angle(p: &Vec3, q: &Vec3, r: &Vec3) -> f64 {
    let (u, w) = (q - p, r - p);
    u.cross(&w).norm().atan2(u.dot(&w))
}

/// The smallest angle of triangle `t` in degrees: the one opposite its
/// shortest side (the law of sines), one `atan2` instead of three.
fn triangle_min_angle(t: &[Vec3; 3]) -> f64 {
    let opposite = |i: usize| (t[(i + 1) % 3] - t[(i + 2) % 3]).norm_squared();
    let i = (0..3).min_by(|&i, &j| opposite(i).total_cmp(&opposite(j))).unwrap_or(0);
    corner_angle(&t[i], &t[(i + 1) % 3], &t[(i + 2) % 3]).to_degrees()
}

/// The input surface the vertices are projected onto: its faces by patch
/// and its feature edges by curve, each in a bucket grid, and the sizing
/// field on its vertices.
struct InputSurface<'a> {
    mesh: &'a SurfaceMesh,
    faces: PrimitiveGrid,
    face_patch: FaceData<u32>,
    segments: PrimitiveGrid,
    /// Per segment of `segments`: its curve and its index along that curve.
    segment_of: Vec<(u32, u32)>,
    segment_ends: Vec<[VertexId; 2]>,
    curves: Vec<InputCurve>,
    size: VertexData<f64>,
    /// A point this close to an input face of its patch is on it (rounding):
    /// its projection is the point itself, found without searching further.
    on_surface: f64,
}

/// [`InputSurface::on_surface`] relative to the bounding-box diagonal.
const ON_SURFACE: f64 = 1e-12;

impl<'a> InputSurface<'a> {
    fn new(mesh: &'a SurfaceMesh, features: &Features, size: VertexData<f64>) -> Self {
        let positions = mesh.positions();
        let faces = PrimitiveGrid::triangles(mesh.face_triangles());
        let face_patch = patches(mesh, &features.is_feature);
        let curves: Vec<InputCurve> = features.curves.iter().map(|c| InputCurve::new(mesh, c)).collect();
        let mut segment_of = Vec::new();
        let mut segment_ends = Vec::new();
        for (c, curve) in features.curves.iter().enumerate() {
            for (i, &e) in curve.edges.iter().enumerate() {
                segment_of.push((c as u32, i as u32));
                segment_ends.push(mesh.edge_vertices(e));
            }
        }
        let segments = PrimitiveGrid::segments(segment_ends.iter().map(|&[a, b]| [positions[a], positions[b]]).collect());
        let on_surface = ON_SURFACE * mesh.bbox_diagonal();
        InputSurface { mesh, faces, face_patch, segments, segment_of, segment_ends, curves, size, on_surface }
    }

    /// The input as a [`DynamicMesh`] with every vertex's constraint.
    fn dynamic_mesh(&self, mesh: &SurfaceMesh, features: &Features) -> DynamicMesh {
        let mut constraint = vec![Constraint::Free; mesh.vertex_count()];
        let mut curve_edges = HashMap::new();
        for (c, curve) in features.curves.iter().enumerate() {
            for &v in &curve.vertices {
                constraint[v.idx()] = Constraint::Curve(c as u32);
            }
            for &e in &curve.edges {
                let [a, b] = mesh.edge_vertices(e);
                curve_edges.insert(edge_key(a.0, b.0), c as u32);
            }
        }
        for &v in &features.corners {
            constraint[v.idx()] = Constraint::Corner;
        }
        DynamicMesh::new(
            mesh.positions().as_slice().to_vec(),
            constraint,
            self.size.as_slice().to_vec(),
            mesh.connectivity().triangles(),
            self.face_patch.as_slice().to_vec(),
            curve_edges,
        )
    }

    /// The closest point to `p` on the input faces of `patch`, and the size there.
    fn onto_patch(&self, p: &Vec3, patch: u32) -> (Vec3, f64) {
        let hit = self.faces.closest_where_unless_within(p, |k| self.face_patch.as_slice()[k] == patch, self.on_surface);
        let Some(hit) = hit else { return (*p, self.size.as_slice()[0]) };
        let corners = self.mesh.face_vertices(crate::mesh::FaceId(hit.index as u32));
        let positions = self.mesh.positions();
        let w = crate::mesh::barycentric(&hit.point, &corners.map(|v| positions[v]));
        (hit.point, (0..3).map(|i| w[i] * self.size[corners[i]]).sum())
    }

    /// The closest point to `p` on the input segments of `curve`.
    fn onto_curve(&self, p: &Vec3, curve: u32) -> CurvePoint {
        let hit = self.segments.closest_where(p, |k| self.segment_of[k].0 == curve);
        let Some(hit) = hit else { return CurvePoint { point: *p, size: self.size.as_slice()[0], arc: 0.0 } };
        let [a, b] = self.segment_ends[hit.index];
        let positions = self.mesh.positions();
        let length = (positions[b] - positions[a]).norm();
        let t = if length > 0.0 { ((hit.point - positions[a]).norm() / length).clamp(0.0, 1.0) } else { 0.0 };
        let input = &self.curves[curve as usize];
        let i = self.segment_of[hit.index].1 as usize;
        let from_start = (hit.point - positions[input.vertices[i]]).norm().min(length);
        CurvePoint { point: hit.point, size: (1.0 - t) * self.size[a] + t * self.size[b], arc: input.arc[i] + from_start }
    }

    /// Where `p` (a point of `curve`) lies along it, as [`Self::onto_curve`] finds it.
    fn arc_of(&self, p: &Vec3, curve: u32) -> f64 {
        self.onto_curve(p, curve).arc
    }

    /// How far the input `curve` strays from the chords that replace its
    /// piece through `middle`: the chords `first`–`middle`–`last` when
    /// `joined` is false (a vertex moved along the curve), the chord
    /// `first`–`last` when it is true (`middle` collapsed). Each point is
    /// on the curve, with its arc length. Infinite when `middle` does not
    /// lie between the other two (an open curve).
    fn chord_stray(&self, curve: u32, [first, middle, last]: [(Vec3, f64); 3], joined: bool) -> f64 {
        let input = &self.curves[curve as usize];
        if input.on_boundary {
            // A boundary slides freely: only a removed vertex is held to the budget.
            return if joined { (crate::quad::closest_on_segment(&middle.0, &first.0, &last.0) - middle.0).norm() } else { 0.0 };
        }
        let Some(forward) = input.runs_forward(first.1, middle.1, last.1) else { return f64::INFINITY };
        let (start, end) = if forward { (first, last) } else { (last, first) };
        if joined {
            return input.stray(self.mesh, start, end);
        }
        input.stray(self.mesh, start, middle).max(input.stray(self.mesh, middle, end))
    }
}

/// A point on an input curve: where it is, the sizing field there and its
/// arc length from the curve's first vertex.
#[derive(Clone, Copy, Debug)]
struct CurvePoint {
    point: Vec3,
    size: f64,
    arc: f64,
}

/// One constrained curve of the input as a polyline parameterized by arc
/// length, so that how far a chord between two of its points strays from
/// it can be measured: a curve vertex slides along its curve and may be
/// collapsed only while the chords stay within the deviation budget, which
/// keeps the kinks of a coarsely faceted curve (a 16-gon rim) in place.
#[derive(Clone, Debug)]
struct InputCurve {
    /// The curve's vertices in order; a closed curve's first is repeated at the end.
    vertices: Vec<VertexId>,
    /// Arc length at each of `vertices`.
    arc: Vec<f64>,
    /// True when arc lengths wrap around: a closed curve, or one that
    /// leaves a corner and comes back to it.
    periodic: bool,
    /// A boundary: it slides freely (see [`InputSurface::chord_stray`]).
    on_boundary: bool,
}

impl InputCurve {
    fn new(mesh: &SurfaceMesh, curve: &crate::features::FeatureCurve) -> Self {
        let positions = mesh.positions();
        let mut vertices = curve.vertices.clone();
        if curve.closed {
            vertices.extend(curve.vertices.first().copied());
        }
        let mut arc = Vec::with_capacity(vertices.len());
        let mut length = 0.0;
        for (i, &v) in vertices.iter().enumerate() {
            if i > 0 {
                length += (positions[v] - positions[vertices[i - 1]]).norm();
            }
            arc.push(length);
        }
        let periodic = vertices.len() > 2 && vertices.first() == vertices.last();
        InputCurve { vertices, arc, periodic, on_boundary: curve.on_boundary }
    }

    fn length(&self) -> f64 {
        self.arc.last().copied().unwrap_or(0.0)
    }

    /// Whether going forward from arc `a` reaches `v` before `b` (`Some(true)`),
    /// going backward does (`Some(false)`), or neither (`None`, an open curve).
    fn runs_forward(&self, a: f64, v: f64, b: f64) -> Option<bool> {
        if self.periodic {
            let length = self.length();
            let ahead = |from: f64, to: f64| (to - from).rem_euclid(length);
            return Some(ahead(a, v) <= ahead(a, b));
        }
        if a <= v && v <= b {
            Some(true)
        } else if b <= v && v <= a {
            Some(false)
        } else {
            None
        }
    }

    /// The largest distance of the curve's vertices strictly between the
    /// two points (going forward from `start` to `end`, wrapping around a
    /// periodic curve) from the chord joining them. The distance to a
    /// segment is convex along each input segment, so the vertices bound it
    /// everywhere.
    fn stray(&self, mesh: &SurfaceMesh, (start, s0): (Vec3, f64), (end, s1): (Vec3, f64)) -> f64 {
        let positions = mesh.positions();
        let inside = |range: std::ops::Range<f64>| {
            let first = self.arc.partition_point(|&s| s <= range.start);
            let last = self.arc.partition_point(|&s| s < range.end);
            self.vertices[first..last.max(first)]
                .iter()
                .map(|&v| (crate::quad::closest_on_segment(&positions[v], &start, &end) - positions[v]).norm())
                .fold(0.0f64, f64::max)
        };
        if s0 <= s1 {
            inside(s0..s1)
        } else if self.periodic {
            inside(s0..f64::INFINITY).max(inside(f64::NEG_INFINITY..s1))
        } else {
            f64::INFINITY
        }
    }
}

/// Patch label of every face: faces joined across non-feature edges share one.
fn patches(mesh: &SurfaceMesh, is_feature: &EdgeData<bool>) -> FaceData<u32> {
    let mut label = FaceData::filled(mesh.face_count(), u32::MAX);
    let mut next = 0;
    for start in mesh.faces() {
        if label[start] != u32::MAX {
            continue;
        }
        label[start] = next;
        let mut stack = vec![start];
        while let Some(f) = stack.pop() {
            for h in mesh.face_halfedges(f) {
                if is_feature[mesh.edge(h)] {
                    continue;
                }
                if let Some(g) = mesh.face(mesh.twin(h)) {
                    if label[g] == u32::MAX {
                        label[g] = next;
                        stack.push(g);
                    }
                }
            }
        }
        next += 1;
    }
    label
}

/// Longest edge over target: split (Botsch & Kobbelt's 4/3).
const SPLIT_RATIO: f64 = 4.0 / 3.0;
/// Shortest edge over target: collapse (their 4/5).
const COLLAPSE_RATIO: f64 = 4.0 / 5.0;
/// Largest turn of a face's normal that a collapse, flip or move may cause
/// (cos 45°): more would fold the surface where it bends.
const MIN_NORMAL_COSINE: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// Smallest twice-area relative to the longest edge squared a new face may have.
const MIN_RELATIVE_AREA: f64 = 1e-8;
/// Sweeps of splits per round at most (see [`split_long_edges`]).
const MAX_SPLIT_SWEEPS: usize = 12;
/// A smoothing move shorter than this fraction of the target length is not
/// made: the vertex has settled, and the move (with its projection onto the
/// input, the costly part) would change no angle by more than about a degree.
const SETTLED_MOVE: f64 = 0.02;
/// Flips around a split vertex at most (see [`legalize`]).
const MAX_LEGALIZING_FLIPS: usize = 64;
/// Delaunay flips per edge at most (see [`delaunay_flips`]).
const MAX_DELAUNAY_FLIPS_PER_EDGE: usize = 4;

fn target_length(mesh: &DynamicMesh, a: u32, b: u32) -> f64 {
    mesh.size[a as usize].min(mesh.size[b as usize])
}

fn length(mesh: &DynamicMesh, a: u32, b: u32) -> f64 {
    (mesh.positions[a as usize] - mesh.positions[b as usize]).norm()
}

/// Flips the edges around the new vertex `m` toward Delaunay (Lawson's
/// legalization after an insertion, the flips of [`delaunay_flip`]): an
/// edge opposite `m` that flips brings two new ones opposite it. Without
/// this, halving the spokes of a CAD fan keeps its hub and crowds vertices
/// around it (abc4.stl: 230k vertices after the first round's splits, for
/// 26k at the end, against 45k with it), which the collapses must then
/// undo. At most [`MAX_LEGALIZING_FLIPS`] flips per vertex.
fn legalize(mesh: &mut DynamicMesh, m: u32, deviation: f64) {
    let mut work: Vec<(u32, u32)> = mesh.incident[m as usize]
        .iter()
        .map(|&t| {
            let [_, x, y] = mesh.rotated_from(t, m);
            (x, y)
        })
        .collect();
    let mut budget = MAX_LEGALIZING_FLIPS;
    while let Some((x, y)) = work.pop() {
        if budget == 0 {
            break;
        }
        if let Some((c, d)) = delaunay_flip(mesh, x, y, deviation) {
            budget -= 1;
            let z = if c == m { d } else { c };
            work.extend([(x, z), (z, y)]);
        }
    }
}

/// Splits every edge longer than [`SPLIT_RATIO`] times its target at its
/// midpoint, projected onto the input (its curve, or its faces' patch), in
/// sweeps over all edges until none is left ([`MAX_SPLIT_SWEEPS`] at most:
/// a very long edge needs several halvings), and makes the edges around
/// each new vertex Delaunay ([`legalize`]). Sweeps, not a work list of the
/// new edges: that would split around the newest vertex first and fan out
/// slivers from it. Returns the number of splits.
fn split_long_edges(mesh: &mut DynamicMesh, surface: &InputSurface, deviation: f64) -> usize {
    let mut splits = 0;
    for _ in 0..MAX_SPLIT_SWEEPS {
        let mut split = false;
        for (a, b) in mesh.edges() {
            if !mesh.has_edge(a, b) || length(mesh, a, b) <= SPLIT_RATIO * target_length(mesh, a, b) {
                continue;
            }
            let m = split_at_middle(mesh, surface, a, b);
            split = true;
            splits += 1;
            legalize(mesh, m, deviation);
        }
        if !split {
            break;
        }
    }
    splits
}

/// Splits edge `a`–`b` at its midpoint projected onto the input (its
/// curve, or its faces' patch); returns the new vertex.
fn split_at_middle(mesh: &mut DynamicMesh, surface: &InputSurface, a: u32, b: u32) -> u32 {
    let middle = 0.5 * (mesh.positions[a as usize] + mesh.positions[b as usize]);
    let (p, size) = match mesh.curve_edge(a, b) {
        Some(curve) => {
            let on = surface.onto_curve(&middle, curve);
            (on.point, on.size)
        }
        None => surface.onto_patch(&middle, mesh.patch[mesh.edge_faces(a, b)[0] as usize]),
    };
    mesh.split(a, b, p, size)
}

/// A boundary vertex whose faces' corners there add up to less than this
/// angle is a spike: the boundary turns by more than 3π/4 (π − 45°) at it,
/// which the field's index rounds to 2 quarters, a cone angle π − 2·π/2 = 0
/// (cf. [`crate::field`]'s impossible cones). 45° and a margin.
const SPIKE_DEGREES: f64 = 50.0;

/// Gives every boundary spike (see [`SPIKE_DEGREES`]) that has none an
/// interior edge off the curves, by splitting the edge opposite its widest
/// corner: the field can then move the quarter the spike cannot hold
/// across that edge to the new vertex (`field::cones`, "spread"), the quad
/// corner of a sharp boundary tip with a valence-3 vertex beside it.
/// Without one (a tip of one triangle, or of two across a crease) the field
/// has no edge to turn on there, and the spike is a cone of angle 0 that no
/// flat metric has. Ragged scan borders and meshes cut along faces are full
/// of such ears. A spike whose faces' opposite edges are all on the
/// boundary (an isolated triangle) has nothing to split. Returns the splits.
fn open_boundary_spikes(mesh: &mut DynamicMesh, surface: &InputSurface) -> usize {
    let mut splits = 0;
    for v in 0..mesh.positions.len() as u32 {
        let i = v as usize;
        if !mesh.vertex_alive[i] || !mesh.is_boundary_vertex(v) {
            continue;
        }
        let free_spoke = mesh.neighbors(v).into_iter().any(|w| mesh.edge_faces(v, w).len() == 2 && mesh.curve_edge(v, w).is_none());
        if free_spoke {
            continue;
        }
        // Each face's corner at v and the edge opposite it.
        let corners: Vec<(f64, u32, u32)> = mesh.incident[i]
            .iter()
            .map(|&t| {
                let [_, x, y] = mesh.rotated_from(t, v);
                let p = &mesh.positions;
                (corner_angle(&p[i], &p[x as usize], &p[y as usize]), x, y)
            })
            .collect();
        if corners.iter().map(|c| c.0).sum::<f64>() >= SPIKE_DEGREES.to_radians() {
            continue;
        }
        let widest = corners.iter().filter(|&&(_, x, y)| mesh.edge_faces(x, y).len() == 2).max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(&(_, x, y)) = widest {
            split_at_middle(mesh, surface, x, y);
            splits += 1;
        }
    }
    splits
}

/// Collapses every edge shorter than [`COLLAPSE_RATIO`] times its target
/// where the constraints, the topology and the geometry allow
/// ([`collapse_keeps_geometry`]): the freer end goes onto the other.
/// Returns the number of collapses.
fn collapse_short_edges(mesh: &mut DynamicMesh, surface: &InputSurface, deviation: f64) -> usize {
    let mut collapses = 0;
    // Only the short edges, shortest first (a collapse changes the lengths
    // around it, so each is tested again when its turn comes).
    let mut short: Vec<(f64, u32, u32)> = mesh
        .edges()
        .into_iter()
        .map(|(a, b)| (length(mesh, a, b), a, b))
        .filter(|&(l, a, b)| l < COLLAPSE_RATIO * target_length(mesh, a, b))
        .collect();
    short.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    for (_, a, b) in short {
        if !mesh.vertex_alive[a as usize] || !mesh.vertex_alive[b as usize] || !mesh.has_edge(a, b) {
            continue;
        }
        if length(mesh, a, b) >= COLLAPSE_RATIO * target_length(mesh, a, b) {
            continue;
        }
        let freedom = |v: u32| match mesh.constraint[v as usize] {
            Constraint::Free => 0,
            Constraint::Curve(_) => 1,
            Constraint::Corner => 2,
        };
        let order = if freedom(a) <= freedom(b) { [(a, b), (b, a)] } else { [(b, a), (a, b)] };
        for (removed, kept) in order {
            if mesh.can_collapse(removed, kept) && collapse_keeps_geometry(mesh, surface, removed, kept, deviation) {
                mesh.collapse(removed, kept);
                collapses += 1;
                break;
            }
        }
    }
    collapses
}

/// Whether moving `removed` onto `kept` leaves every changed face turned by
/// less than 45°, not degenerate and with no edge over the split length, and
/// the removed vertex (a point of the input) within `deviation` of the new
/// faces, and for a curve vertex the input curve between its new
/// neighbours within `deviation` of the segment that joins them.
fn collapse_keeps_geometry(mesh: &DynamicMesh, surface: &InputSurface, removed: u32, kept: u32, deviation: f64) -> bool {
    let p = mesh.positions[kept as usize];
    let old = mesh.positions[removed as usize];
    let mut nearest = f64::INFINITY;
    for &t in &mesh.incident[removed as usize] {
        let tri = mesh.triangles[t as usize];
        if tri.contains(&kept) {
            continue;
        }
        let corners = tri.map(|v| if v == removed { p } else { mesh.positions[v as usize] });
        if !keeps_face(mesh, t, &corners) {
            return false;
        }
        for &v in &tri {
            if v != removed && length(mesh, kept, v) > SPLIT_RATIO * target_length(mesh, kept, v) {
                return false;
            }
        }
        nearest = nearest.min((crate::quad::closest_on_triangle(&old, &corners) - old).norm());
    }
    if nearest > deviation {
        return false;
    }
    if let Constraint::Curve(curve) = mesh.constraint[removed as usize] {
        let other = mesh
            .neighbors(removed)
            .into_iter()
            .find(|&x| x != kept && mesh.curve_edge(removed, x) == Some(curve));
        if let Some(x) = other {
            let q = mesh.positions[x as usize];
            let ends = [(p, surface.arc_of(&p, curve)), (old, surface.arc_of(&old, curve)), (q, surface.arc_of(&q, curve))];
            if surface.chord_stray(curve, ends, true) > deviation {
                return false;
            }
        }
    }
    true
}

/// Whether face `t` with its corners moved to `corners` (a collapse or a
/// smoothing move) is not degenerate and turned by less than 45°.
fn keeps_face(mesh: &DynamicMesh, t: u32, corners: &[Vec3; 3]) -> bool {
    let (normal, area2) = DynamicMesh::normal_of(&corners[0], &corners[1], &corners[2]);
    let longest = (0..3).map(|i| (corners[i] - corners[(i + 1) % 3]).norm_squared()).fold(0.0, f64::max);
    area2 > MIN_RELATIVE_AREA * longest && normal.dot(&mesh.face_normal(t)) >= MIN_NORMAL_COSINE
}

/// Whether the flip of `a`–`b` into `c`–`d` keeps the surface: both new
/// faces non-degenerate and facing like the old pair, bent against each
/// other by under 45°, and the new edge within `deviation` of the old one
/// (the flip moves the surface by the distance between the diagonals).
fn flip_keeps_geometry(mesh: &DynamicMesh, a: u32, b: u32, c: u32, d: u32, deviation: f64) -> bool {
    let [pa, pb, pc, pd] = [a, b, c, d].map(|v| mesh.positions[v as usize]);
    let (n1, area1) = DynamicMesh::normal_of(&pa, &pd, &pc);
    let (n2, area2) = DynamicMesh::normal_of(&pd, &pb, &pc);
    let longest = (pc - pd).norm_squared().max((pa - pb).norm_squared());
    if area1 <= MIN_RELATIVE_AREA * longest || area2 <= MIN_RELATIVE_AREA * longest || n1.dot(&n2) < MIN_NORMAL_COSINE {
        return false;
    }
    let old = DynamicMesh::normal_of(&pa, &pb, &pc).0 + DynamicMesh::normal_of(&pb, &pa, &pd).0;
    if n1.dot(&old) <= 0.0 || n2.dot(&old) <= 0.0 {
        return false;
    }
    segment_distance(&pa, &pb, &pc, &pd) <= deviation
}

/// Distance between segments `p0 p1` and `q0 q1` (closest points by the
/// clamped parameters; exact for the non-parallel case that matters here).
fn segment_distance(p0: &Vec3, p1: &Vec3, q0: &Vec3, q1: &Vec3) -> f64 {
    let (u, v, w) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, b, c, d, e) = (u.dot(&u), u.dot(&v), v.dot(&v), u.dot(&w), v.dot(&w));
    let denominator = a * c - b * b;
    let s = if denominator > 1e-300 { ((b * e - c * d) / denominator).clamp(0.0, 1.0) } else { 0.0 };
    let t = if c > 0.0 { ((b * s + e) / c).clamp(0.0, 1.0) } else { 0.0 };
    let s = if a > 0.0 { ((b * t - d) / a).clamp(0.0, 1.0) } else { 0.0 };
    ((p0 + u * s) - (q0 + v * t)).norm()
}

/// Flips every edge whose flip brings its four vertices closer to valence
/// 6 (4 on the boundary), where the geometry allows. Returns the number
/// of flips.
fn equalize_valences(mesh: &mut DynamicMesh, deviation: f64) -> usize {
    let mut flips = 0;
    for (a, b) in mesh.edges() {
        let Some(tips) = mesh.flip_tips(a, b) else { continue };
        let (c, d) = (tips.2, tips.3);
        let off = |v: u32, change: i64| {
            let ideal = if mesh.is_boundary_vertex(v) { 4 } else { 6 };
            (mesh.degree(v) as i64 + change - ideal).abs()
        };
        let before = off(a, 0) + off(b, 0) + off(c, 0) + off(d, 0);
        let after = off(a, -1) + off(b, -1) + off(c, 1) + off(d, 1);
        if after >= before {
            continue;
        }
        // A valence flip may not make a small angle (the Delaunay flips
        // could only undo it, and on a bent pair not always).
        let (old, new) = flip_min_angles(mesh, a, b, c, d);
        if new >= old.min(SMALL_ANGLE_DEGREES) && flip_keeps_geometry(mesh, a, b, c, d, deviation) {
            mesh.flip(a, b, tips);
            flips += 1;
        }
    }
    flips
}

/// The smallest angle (degrees) of the faces `[a, b, c]`, `[b, a, d]` of
/// edge `a`–`b`, and of the pair `[a, d, c]`, `[d, b, c]` its flip makes.
fn flip_min_angles(mesh: &DynamicMesh, a: u32, b: u32, c: u32, d: u32) -> (f64, f64) {
    let [pa, pb, pc, pd] = [a, b, c, d].map(|v| mesh.positions[v as usize]);
    let old = triangle_min_angle(&[pa, pb, pc]).min(triangle_min_angle(&[pb, pa, pd]));
    let new = triangle_min_angle(&[pa, pd, pc]).min(triangle_min_angle(&[pd, pb, pc]));
    (old, new)
}

/// Flips edges whose two opposite angles sum to more than π (the Delaunay
/// criterion) where the flip raises the pair's smallest angle, until none
/// is left: a flip puts the four edges around it back on the work list. On
/// a bent pair the criterion alone can lower the smallest angle, hence the
/// second test, which also rules out cycles; the cap
/// ([`MAX_DELAUNAY_FLIPS_PER_EDGE`] per edge) bounds the time.
fn delaunay_flips(mesh: &mut DynamicMesh, deviation: f64) {
    let mut work = mesh.edges();
    let mut budget = MAX_DELAUNAY_FLIPS_PER_EDGE * work.len();
    while let Some((a, b)) = work.pop() {
        if let Some((c, d)) = delaunay_flip(mesh, a, b, deviation) {
            work.extend([(a, c), (c, b), (b, d), (d, a)]);
            budget -= 1;
            if budget == 0 {
                break;
            }
        }
    }
}

/// Flips `a`–`b` into `c`–`d` when its opposite angles sum to more than π,
/// the flip raises the pair's smallest angle and keeps the geometry; returns
/// the tips `(c, d)` when it flipped.
fn delaunay_flip(mesh: &mut DynamicMesh, a: u32, b: u32, deviation: f64) -> Option<(u32, u32)> {
    let tips = mesh.flip_tips(a, b)?;
    let (c, d) = (tips.2, tips.3);
    let [pa, pb, pc, pd] = [a, b, c, d].map(|v| mesh.positions[v as usize]);
    let opposite = corner_angle(&pc, &pa, &pb) + corner_angle(&pd, &pa, &pb);
    if opposite <= std::f64::consts::PI + 1e-9 {
        return None;
    }
    let (old, new) = flip_min_angles(mesh, a, b, c, d);
    if new > old && flip_keeps_geometry(mesh, a, b, c, d, deviation) {
        mesh.flip(a, b, tips);
        Some((c, d))
    } else {
        None
    }
}

/// Tangential smoothing (Botsch & Kobbelt §3, step 4): a free vertex moves
/// toward the area-weighted centroid of its faces within its tangent plane,
/// a curve vertex toward the middle of its two curve neighbours, and each
/// is projected back onto the input (its patch or its curve); a move that
/// would turn a face by 45° or more is not made, nor one shorter than
/// [`SETTLED_MOVE`]. Returns the number of moves.
fn smooth(mesh: &mut DynamicMesh, surface: &InputSurface, deviation: f64) -> usize {
    let mut moves = 0;
    for v in 0..mesh.positions.len() as u32 {
        if !mesh.vertex_alive[v as usize] || mesh.incident[v as usize].is_empty() {
            continue;
        }
        let p = mesh.positions[v as usize];
        let (target, size) = match mesh.constraint[v as usize] {
            Constraint::Corner => continue,
            Constraint::Free => {
                let (mut centroid, mut normal, mut total) = (Vec3::zeros(), Vec3::zeros(), 0.0);
                for &t in &mesh.incident[v as usize] {
                    let [a, b, c] = mesh.triangles[t as usize].map(|u| mesh.positions[u as usize]);
                    let (n, area2) = DynamicMesh::normal_of(&a, &b, &c);
                    centroid += (a + b + c) / 3.0 * area2;
                    normal += n * area2;
                    total += area2;
                }
                if total <= 0.0 {
                    continue;
                }
                let n = normal.normalize();
                let step = centroid / total - p;
                let tangential = step - n * n.dot(&step);
                if tangential.norm() < SETTLED_MOVE * mesh.size[v as usize] {
                    continue;
                }
                let patch = mesh.patch[mesh.incident[v as usize][0] as usize];
                surface.onto_patch(&(p + tangential), patch)
            }
            Constraint::Curve(curve) => {
                let ends: Vec<u32> = mesh
                    .neighbors(v)
                    .into_iter()
                    .filter(|&x| mesh.curve_edge(v, x) == Some(curve))
                    .collect();
                let [a, b] = ends[..] else { continue };
                let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
                let middle = 0.5 * (pa + pb);
                if (middle - p).norm() < SETTLED_MOVE * mesh.size[v as usize] {
                    continue;
                }
                let on = surface.onto_curve(&middle, curve);
                // A vertex at a kink of a coarsely faceted curve stays there
                // unless the chords to its neighbours keep within the budget.
                let ends = [(pa, surface.arc_of(&pa, curve)), (on.point, on.arc), (pb, surface.arc_of(&pb, curve))];
                if surface.chord_stray(curve, ends, false) > deviation {
                    continue;
                }
                (on.point, on.size)
            }
        };
        let keeps = mesh.incident[v as usize].iter().all(|&t| {
            let corners = mesh.triangles[t as usize].map(|u| if u == v { target } else { mesh.positions[u as usize] });
            keeps_face(mesh, t, &corners)
        });
        if keeps {
            mesh.positions[v as usize] = target;
            mesh.size[v as usize] = size;
            moves += 1;
        }
    }
    moves
}


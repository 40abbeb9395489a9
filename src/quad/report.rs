//! The quality report of an extracted quad mesh against its input (issue 6
//! acceptance metrics): counts, irregular vertices, element quality (scaled
//! Jacobian, corner angles, aspect ratio), orientation against the input
//! normals, two-sided Hausdorff distance and feature preservation.
//!
//! Every metric is a small function on one quad (or one point set), so each
//! can be checked on hand-made quads; [`quality_report`] assembles them.

use super::spatial::PrimitiveGrid;
use super::topology::{poly_topology, PolyTopology};
use super::QuadMesh;
use crate::mesh::{EdgeId, FaceData, SurfaceMesh, Vec3};
use serde::Serialize;
use std::collections::{BTreeMap, HashSet};

/// Feature samples must lie this close to a quad edge, relative to the
/// input's bounding-box diagonal (issue 6: 0.5 %).
pub const FEATURE_TOLERANCE: f64 = 0.005;

/// Min, mean, first percentile and max of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Number of values.
    pub count: usize,
    /// Smallest value (0 when empty).
    pub min: f64,
    /// 1st percentile: the value below which 1 % of the sample lies.
    pub p01: f64,
    /// Mean value.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
}

/// Summarizes `values` (reordered in place). NaNs sort last.
pub fn summarize(values: &mut [f64]) -> Summary {
    if values.is_empty() {
        return Summary::default();
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Summary {
        count: n,
        min: values[0],
        p01: values[(n - 1) / 100],
        mean: values.iter().sum::<f64>() / n as f64,
        max: values[n - 1],
    }
}

/// Two-sided Hausdorff distance between two surfaces, from point samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct HausdorffDistance {
    /// max over quad-mesh samples of the distance to the input.
    pub quad_to_input: f64,
    /// max over input samples of the distance to the quad mesh.
    pub input_to_quad: f64,
    /// The larger of the two.
    pub two_sided: f64,
    /// `two_sided` divided by the input's bounding-box diagonal.
    pub relative: f64,
    /// Mean distance over every eighth point of both sample sets (vertices
    /// first, then the samples), relative to the diagonal.
    pub mean_relative: f64,
}

/// Fraction of feature samples near a quad edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FeaturePreservation {
    /// Points sampled along the input's feature edges.
    pub samples: usize,
    /// Samples within the tolerance of a quad-mesh edge.
    pub within: usize,
    /// `within / samples` (1 when there are no features).
    pub fraction: f64,
    /// The tolerance used, absolute.
    pub tolerance: f64,
    /// Largest sample distance relative to the diagonal.
    pub max_relative: f64,
}

/// The quality report; see the [module docs](self).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct QualityReport {
    /// Vertices used by a face.
    pub vertices: usize,
    /// All faces.
    pub faces: usize,
    /// Quadrilaterals.
    pub quads: usize,
    /// Faces that are not quadrilaterals.
    pub non_quads: usize,
    /// Manifoldness, orientation, boundary loops, genus.
    pub topology: PolyTopology,
    /// Interior vertices by number of incident faces, valence 4 left out.
    pub irregular_interior: BTreeMap<usize, usize>,
    /// Boundary vertices by number of incident faces, valence 2 left out.
    pub irregular_boundary: BTreeMap<usize, usize>,
    /// Per quad: the smallest corner's scaled Jacobian.
    pub scaled_jacobian: Summary,
    /// Per corner: |angle − 90°|, degrees.
    pub angle_deviation_deg: Summary,
    /// Per quad: longest over shortest edge.
    pub aspect_ratio: Summary,
    /// Boundary vertices lying on another boundary edge (to 1e-9 of the
    /// diagonal): a vertex of one face in the middle of another's edge.
    pub t_junctions: usize,
    /// Quads whose normal points against the nearest input face's normal.
    pub flipped_quads: usize,
    /// Distance between the quad mesh and the input.
    pub hausdorff: HausdorffDistance,
    /// Feature edges followed by quad edges.
    pub feature_preservation: FeaturePreservation,
    /// The input's bounding-box diagonal (the length unit of the relative numbers).
    pub bbox_diagonal: f64,
}

fn to_vec3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

/// The quad's unit normal by Newell's method (the area vector of the
/// polygon, well defined for non-planar quads); zero for a degenerate quad.
pub fn quad_normal(p: &[Vec3; 4]) -> Vec3 {
    let mut n = Vec3::zeros();
    for i in 0..4 {
        n += p[i].cross(&p[(i + 1) % 4]);
    }
    let len = n.norm();
    if len > 0.0 {
        n / len
    } else {
        n
    }
}

/// Scaled Jacobian of a quad: the minimum over its corners of
/// `n · (e₁ × e₂) / (|e₁| |e₂|)`, with `e₁`, `e₂` the corner's edges (to the
/// next and previous vertex) and `n` the [`quad_normal`]. 1 for a square,
/// ≤ 0 at a reflex or folded corner.
pub fn scaled_jacobian(p: &[Vec3; 4]) -> f64 {
    let n = quad_normal(p);
    (0..4)
        .map(|i| {
            let (e1, e2) = (p[(i + 1) % 4] - p[i], p[(i + 3) % 4] - p[i]);
            let scale = e1.norm() * e2.norm();
            if scale > 0.0 {
                n.dot(&e1.cross(&e2)) / scale
            } else {
                -1.0
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// |corner angle − 90°| at each of the four corners, degrees.
pub fn corner_angle_deviations(p: &[Vec3; 4]) -> [f64; 4] {
    std::array::from_fn(|i| {
        let (e1, e2) = (p[(i + 1) % 4] - p[i], p[(i + 3) % 4] - p[i]);
        let angle = e1.angle(&e2).to_degrees();
        (angle - 90.0).abs()
    })
}

/// Longest edge over shortest edge (infinite for a zero-length edge).
pub fn aspect_ratio(p: &[Vec3; 4]) -> f64 {
    let lengths: Vec<f64> = (0..4).map(|i| (p[(i + 1) % 4] - p[i]).norm()).collect();
    let (lo, hi) = lengths.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// The quad mesh's faces as triangles (quads split along 0–2, polygons as fans).
fn quad_triangles(quad: &QuadMesh) -> Vec<[Vec3; 3]> {
    let mut out = Vec::with_capacity(2 * quad.face_count());
    for f in quad.faces() {
        for i in 1..f.len().saturating_sub(1) {
            out.push([f[0], f[i], f[i + 1]].map(|v| to_vec3(quad.positions[v as usize])));
        }
    }
    out
}

/// Samples per face of each surface for the Hausdorff distance, with at
/// least [`MIN_HAUSDORFF_SAMPLES`] and at most [`MAX_HAUSDORFF_SAMPLES`] per
/// surface: dense enough that the maximum is found inside large faces too
/// (bunny: 0.89% from vertices and centroids, 1.02% densely), bounded so
/// that a 300k-triangle mesh is measured in a few hundred milliseconds.
pub const HAUSDORFF_SAMPLES_PER_FACE: usize = 20;
/// See [`HAUSDORFF_SAMPLES_PER_FACE`].
pub const MIN_HAUSDORFF_SAMPLES: usize = 100_000;
/// See [`HAUSDORFF_SAMPLES_PER_FACE`].
pub const MAX_HAUSDORFF_SAMPLES: usize = 400_000;

/// Deterministic area-uniform samples of a triangulated surface: triangle
/// `t` split into `m_t²` congruent sub-triangles (`m_t` ≥ 1, `m_t²`
/// proportional to its area, the total near the budget above), their
/// centroids, grouped per triangle. A stratified pattern: every sub-triangle
/// holds exactly one sample, so no region of the surface is left unsampled
/// by chance and the result is the same on every run and platform.
pub(crate) struct SurfaceSamples {
    pub(crate) points: Vec<Vec3>,
    /// The samples of triangle `t` are `points[start[t]..start[t + 1]]`.
    start: Vec<usize>,
}

impl SurfaceSamples {
    pub(crate) fn of(triangles: &[[Vec3; 3]]) -> Self {
        let area = |t: &[Vec3; 3]| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm();
        let total: f64 = triangles.iter().map(area).sum();
        let budget = (HAUSDORFF_SAMPLES_PER_FACE * triangles.len()).clamp(MIN_HAUSDORFF_SAMPLES, MAX_HAUSDORFF_SAMPLES);
        let per_area = if total > 0.0 { budget as f64 / total } else { 0.0 };
        let mut points = Vec::with_capacity(budget + triangles.len());
        let mut start = Vec::with_capacity(triangles.len() + 1);
        for t in triangles {
            start.push(points.len());
            let m = ((area(t) * per_area).sqrt().round() as usize).max(1);
            sub_triangle_centroids(t, m, &mut points);
        }
        start.push(points.len());
        SurfaceSamples { points, start }
    }

    fn of_triangle(&self, t: usize) -> &[Vec3] {
        &self.points[self.start[t]..self.start[t + 1]]
    }
}

/// The centroids of the `m²` sub-triangles of `t` cut by lines parallel to
/// its sides at steps of 1/m (barycentric (i + ⅓, j + ⅓)/m for the upright
/// ones, (i + ⅔, j + ⅔)/m for the inverted ones).
fn sub_triangle_centroids(t: &[Vec3; 3], m: usize, out: &mut Vec<Vec3>) {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let step = 1.0 / m as f64;
    for i in 0..m {
        for j in 0..m - i {
            let (u, v) = (i as f64, j as f64);
            out.push(t[0] + e1 * ((u + 1.0 / 3.0) * step) + e2 * ((v + 1.0 / 3.0) * step));
            if i + j + 1 < m {
                out.push(t[0] + e1 * ((u + 2.0 / 3.0) * step) + e2 * ((v + 2.0 / 3.0) * step));
            }
        }
    }
}

/// Distances to the surface in a grid for a run of queries in order
/// (infinite when the grid is empty): each query is hinted with the
/// previous one's closest primitive ([`PrimitiveGrid::closest_near`]), so
/// consecutive samples of one triangle cost a few triangle tests each.
struct DistanceWalk<'a> {
    grid: &'a PrimitiveGrid,
    last: Option<usize>,
}

impl<'a> DistanceWalk<'a> {
    fn over(grid: &'a PrimitiveGrid) -> Self {
        DistanceWalk { grid, last: None }
    }

    fn distance(&mut self, p: &Vec3) -> f64 {
        let hit = self.grid.closest_near(p, self.last);
        self.last = hit.map(|c| c.index);
        hit.map_or(f64::INFINITY, |c| c.distance)
    }
}

/// Two-sided Hausdorff distance between `quad` and `input`: the larger of
/// the two directed maxima, each over every vertex of one surface and its
/// dense area-uniform samples ([`SurfaceSamples`]) against the other
/// (Cignoni, Rocchini, Scopigno 1998, "Metro: measuring error on simplified
/// surfaces": sampled one-sided distances, taken both ways). The maxima are
/// exact over every sample, found with an early break
/// ([`directed_distance`]); the mean is over every [`MEAN_STRIDE`]-th point.
pub fn hausdorff_distance(quad: &QuadMesh, input: &SurfaceMesh) -> HausdorffDistance {
    hausdorff_with(&input_grid(input), quad, input, input.bbox_diagonal())
}

fn hausdorff_with(input_grid: &PrimitiveGrid, quad: &QuadMesh, input: &SurfaceMesh, diagonal: f64) -> HausdorffDistance {
    let triangles = quad_triangles(quad);
    let mut used = vec![false; quad.positions.len()];
    for &v in quad.faces().flatten() {
        used[v as usize] = true;
    }
    let vertices = quad.positions.iter().zip(&used).filter(|(_, &u)| u).map(|(&p, _)| to_vec3(p));
    let quad_samples = SurfaceSamples::of(&triangles);
    let forward =
        directed_distance(input_grid, &face_neighbors(input), vertices.chain(quad_samples.points.iter().copied()), MEAN_STRIDE);
    let input_samples = SurfaceSamples::of(&input.face_triangles());
    let input_points = input.positions().as_slice().iter().copied().chain(input_samples.points.iter().copied());
    // The quad mesh's triangles come without adjacency: the hint alone.
    let backward = directed_distance(&PrimitiveGrid::triangles(triangles), &[], input_points, MEAN_STRIDE);
    let two_sided = forward.max.max(backward.max);
    let mean = (forward.sum + backward.sum) / (forward.count + backward.count).max(1) as f64;
    HausdorffDistance {
        quad_to_input: forward.max,
        input_to_quad: backward.max,
        two_sided,
        relative: two_sided / diagonal,
        mean_relative: mean / diagonal,
    }
}

/// Every this many points of a directed distance is measured exactly for
/// the mean ([`HausdorffDistance::mean_relative`]); the others only as far
/// as the maximum needs. A regular subset of area-uniform samples is
/// area-uniform too, so the mean is the same estimate at an eighth of the
/// exact closest-point searches.
const MEAN_STRIDE: usize = 8;

/// A directed distance from a run of points to a surface: the largest one
/// over all points (exact) and the sum over the points measured for the mean.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct DirectedDistance {
    pub(crate) max: f64,
    pub(crate) sum: f64,
    pub(crate) count: usize,
}

/// The largest distance from `points` to the primitives of `grid`, with
/// the early break of Taha & Hanbury 2015 ("An efficient algorithm for
/// calculating the exact Hausdorff distance", §4.2): a point within the
/// largest distance so far of the previous point's closest primitive, or of
/// a primitive next to it (`neighbors`, the grid's faces' adjacency; empty
/// for none), cannot raise the maximum, so most points cost one distance
/// test instead of a grid search; the maximum is the same as without the
/// break. Every `mean_stride`-th point (none for 0) is also measured
/// exactly and summed. Points that follow each other on the surface (the
/// samples of one triangle, in order) make the break fire most.
pub(crate) fn directed_distance(
    grid: &PrimitiveGrid,
    neighbors: &[[u32; 3]],
    points: impl IntoIterator<Item = Vec3>,
    mean_stride: usize,
) -> DirectedDistance {
    let mut out = DirectedDistance::default();
    let mut seed: Option<usize> = None;
    for (i, p) in points.into_iter().enumerate() {
        if mean_stride > 0 && i % mean_stride == 0 {
            if let Some(hit) = grid.closest_near(&p, seed) {
                out.max = out.max.max(hit.distance);
                out.sum += hit.distance;
                out.count += 1;
                seed = Some(hit.index);
            }
            continue;
        }
        if let Some(k) = seed {
            let near = |k: usize| grid.distance_to_primitive(k, &p) <= out.max;
            if near(k) {
                continue;
            }
            if let Some(&next) = neighbors.get(k).and_then(|n| n.iter().find(|&&g| near(g as usize))) {
                seed = Some(next as usize);
                continue;
            }
        }
        if let Some(hit) = grid.closest_unless_within(&p, out.max) {
            out.max = out.max.max(hit.distance);
            seed = Some(hit.index);
        }
    }
    out
}

/// The faces across the three edges of every face (itself across a boundary edge).
pub(crate) fn face_neighbors(mesh: &SurfaceMesh) -> Vec<[u32; 3]> {
    mesh.faces()
        .map(|f| {
            let mut out = [f.0; 3];
            for (slot, h) in out.iter_mut().zip(mesh.face_halfedges(f)) {
                if let Some(g) = mesh.face(mesh.twin(h)) {
                    *slot = g.0;
                }
            }
            out
        })
        .collect()
}

/// Per input face the largest distance to the quad mesh (`quad_grid`) of
/// its corners and its dense samples.
fn input_side_distances(quad_grid: &PrimitiveGrid, input: &SurfaceMesh) -> Vec<f64> {
    let p = input.positions();
    let mut walk = DistanceWalk::over(quad_grid);
    let at_vertices: Vec<f64> = p.as_slice().iter().map(|q| walk.distance(q)).collect();
    let samples = SurfaceSamples::of(&input.face_triangles());
    input
        .faces()
        .map(|f| {
            let corners = input.face_vertices(f).iter().fold(0.0f64, |m, v| m.max(at_vertices[v.idx()]));
            samples.of_triangle(f.idx()).iter().fold(corners, |m, q| m.max(walk.distance(q)))
        })
        .collect()
}

/// How far each input face lies from `quad`: the largest distance of its
/// corners and its dense samples (the input side of [`hausdorff_distance`],
/// per face; its maximum is `input_to_quad`), which says where
/// [`crate::param::sizing`] should refine.
pub fn input_face_distances(quad: &QuadMesh, input: &SurfaceMesh) -> FaceData<f64> {
    FaceData::from_vec(input_side_distances(&PrimitiveGrid::triangles(quad_triangles(quad)), input))
}

/// The closest-point grid over the input's faces (indices are face ids).
pub(super) fn input_grid(input: &SurfaceMesh) -> PrimitiveGrid {
    PrimitiveGrid::triangles(input.face_triangles())
}

/// Samples four points on each feature edge and counts those within
/// `tolerance` of an edge of `quad`.
pub fn feature_preservation(
    quad: &QuadMesh,
    input: &SurfaceMesh,
    features: &[EdgeId],
    tolerance: f64,
) -> FeaturePreservation {
    let diagonal = input.bbox_diagonal();
    let mut edges = HashSet::new();
    for f in quad.faces() {
        for i in 0..f.len() {
            let (a, b) = (f[i], f[(i + 1) % f.len()]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let segments: Vec<[Vec3; 2]> = edges
        .iter()
        .map(|&(a, b)| [to_vec3(quad.positions[a as usize]), to_vec3(quad.positions[b as usize])])
        .collect();
    let grid = PrimitiveGrid::segments(segments);
    let p = input.positions();
    let (mut samples, mut within, mut max) = (0, 0, 0.0f64);
    for &e in features {
        let [a, b] = input.edge_vertices(e).map(|v| p[v]);
        for t in [0.125, 0.375, 0.625, 0.875] {
            let q = a + (b - a) * t;
            let d = grid.closest(&q).map_or(f64::INFINITY, |c| c.distance);
            samples += 1;
            within += usize::from(d <= tolerance);
            max = max.max(d);
        }
    }
    FeaturePreservation {
        samples,
        within,
        fraction: if samples == 0 { 1.0 } else { within as f64 / samples as f64 },
        tolerance,
        max_relative: max / diagonal,
    }
}

/// Boundary vertices of `quad` that lie on a boundary edge they are not an
/// end of (within `tolerance`): T-junctions, which topology alone shows only
/// as extra boundary.
pub fn t_junctions(quad: &QuadMesh, tolerance: f64) -> usize {
    let mut directed = HashSet::new();
    for f in quad.faces() {
        for i in 0..f.len() {
            directed.insert((f[i], f[(i + 1) % f.len()]));
        }
    }
    let boundary: Vec<(u32, u32)> = directed.iter().copied().filter(|&(a, b)| !directed.contains(&(b, a))).collect();
    let p = |v: u32| to_vec3(quad.positions[v as usize]);
    let grid = PrimitiveGrid::segments(boundary.iter().map(|&(a, b)| [p(a), p(b)]).collect());
    let mut vertices: Vec<u32> = boundary.iter().flat_map(|&(a, b)| [a, b]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    vertices
        .iter()
        .filter(|&&v| {
            grid.within(&p(v), tolerance).iter().any(|&k| {
                let (a, b) = boundary[k];
                a != v && b != v && (p(a) - p(v)).norm() > tolerance && (p(b) - p(v)).norm() > tolerance
            })
        })
        .count()
}

/// Vertices by number of incident faces, interior and boundary apart.
fn valences(quad: &QuadMesh) -> (BTreeMap<usize, usize>, BTreeMap<usize, usize>) {
    let n = quad.positions.len();
    let mut count = vec![0usize; n];
    let mut directed = HashSet::new();
    for f in quad.faces() {
        for i in 0..f.len() {
            count[f[i] as usize] += 1;
            directed.insert((f[i], f[(i + 1) % f.len()]));
        }
    }
    let mut boundary = vec![false; n];
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
        }
    }
    let (mut interior_map, mut boundary_map) = (BTreeMap::new(), BTreeMap::new());
    for v in 0..n {
        match (boundary[v], count[v]) {
            (_, 0) | (false, 4) | (true, 2) => {}
            (false, c) => *interior_map.entry(c).or_insert(0) += 1,
            (true, c) => *boundary_map.entry(c).or_insert(0) += 1,
        }
    }
    (interior_map, boundary_map)
}

/// The full report of `quad` against `input`, whose feature edges are
/// `features`. O((V + F) · cost of a closest-point query).
pub fn quality_report(quad: &QuadMesh, input: &SurfaceMesh, features: &[EdgeId]) -> QualityReport {
    let diagonal = input.bbox_diagonal();
    let topology = poly_topology(quad.positions.len(), quad.faces());
    let (irregular_interior, irregular_boundary) = valences(quad);
    let input_grid = input_grid(input);
    let normals = input.face_normals();
    let (mut jacobians, mut angles, mut aspects) = (Vec::new(), Vec::new(), Vec::new());
    let mut flipped_quads = 0;
    for q in &quad.quads {
        let p = q.map(|v| to_vec3(quad.positions[v as usize]));
        jacobians.push(scaled_jacobian(&p));
        angles.extend(corner_angle_deviations(&p));
        aspects.push(aspect_ratio(&p));
        let centre = (p[0] + p[1] + p[2] + p[3]) / 4.0;
        if let Some(c) = input_grid.closest(&centre) {
            if quad_normal(&p).dot(&normals.as_slice()[c.index]) < 0.0 {
                flipped_quads += 1;
            }
        }
    }
    QualityReport {
        vertices: topology.vertices,
        faces: quad.face_count(),
        quads: quad.quads.len(),
        non_quads: quad.polygons.len(),
        topology,
        irregular_interior,
        irregular_boundary,
        scaled_jacobian: summarize(&mut jacobians),
        angle_deviation_deg: summarize(&mut angles),
        aspect_ratio: summarize(&mut aspects),
        t_junctions: t_junctions(quad, 1e-9 * diagonal),
        flipped_quads,
        hausdorff: hausdorff_with(&input_grid, quad, input, diagonal),
        feature_preservation: feature_preservation(quad, input, features, FEATURE_TOLERANCE * diagonal),
        bbox_diagonal: diagonal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::IndexedMesh;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }
    const SQUARE: [[f64; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

    fn square() -> [Vec3; 4] {
        SQUARE.map(to_vec3)
    }

    #[test]
    fn a_square_is_perfect() {
        let p = square();
        assert!((scaled_jacobian(&p) - 1.0).abs() < 1e-12);
        assert!(corner_angle_deviations(&p).iter().all(|d| d.abs() < 1e-9));
        assert_eq!(aspect_ratio(&p), 1.0);
        assert_eq!(quad_normal(&p), v(0.0, 0.0, 1.0));
    }

    #[test]
    fn a_rhombus_and_a_dart_are_worse() {
        // Rhombus with 60° / 120° corners: SJ = sin 60°, deviation 30°.
        let s = 3f64.sqrt() / 2.0;
        let rhombus = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(1.5, s, 0.0), v(0.5, s, 0.0)];
        assert!((scaled_jacobian(&rhombus) - s).abs() < 1e-12);
        assert!(corner_angle_deviations(&rhombus).iter().all(|d| (d - 30.0).abs() < 1e-9));
        // A dart (one reflex corner) has a negative scaled Jacobian.
        let dart = [v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0), v(0.5, 0.5, 0.0), v(0.0, 2.0, 0.0)];
        assert!(scaled_jacobian(&dart) < 0.0);
        let thin = [v(0.0, 0.0, 0.0), v(4.0, 0.0, 0.0), v(4.0, 1.0, 0.0), v(0.0, 1.0, 0.0)];
        assert_eq!(aspect_ratio(&thin), 4.0);
    }

    #[test]
    fn a_t_junction_is_found() {
        // Two unit quads on the left, one 1 × 2 quad on the right: vertex 2
        // at (1, 1) sits in the middle of the right quad's edge.
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
        ];
        let quad = QuadMesh { positions, quads: vec![[0, 1, 2, 3], [3, 2, 4, 5], [1, 6, 7, 4]], polygons: vec![] };
        assert_eq!(t_junctions(&quad, 1e-9), 1);
        let fine = QuadMesh { quads: vec![[0, 1, 2, 3], [3, 2, 4, 5]], ..quad };
        assert_eq!(t_junctions(&fine, 1e-9), 0);
    }

    #[test]
    fn summary_percentile() {
        let mut values: Vec<f64> = (0..=200).map(|i| i as f64).rev().collect();
        let s = summarize(&mut values);
        assert_eq!((s.count, s.min, s.p01, s.max), (201, 0.0, 2.0, 200.0));
        assert!((s.mean - 100.0).abs() < 1e-12);
    }

    fn unit_square_input() -> SurfaceMesh {
        SurfaceMesh::new(&IndexedMesh { positions: SQUARE.to_vec(), triangles: vec![[0, 1, 2], [0, 2, 3]] }).unwrap()
    }

    #[test]
    fn report_on_the_square_itself() {
        let input = unit_square_input();
        let quad = QuadMesh { positions: SQUARE.to_vec(), quads: vec![[0, 1, 2, 3]], polygons: vec![] };
        let features: Vec<EdgeId> = input.edges().filter(|&e| input.is_boundary_edge(e)).collect();
        let r = quality_report(&quad, &input, &features);
        assert_eq!((r.vertices, r.quads, r.flipped_quads), (4, 1, 0));
        assert!(r.hausdorff.two_sided < 1e-12);
        assert_eq!(r.feature_preservation.samples, 16);
        assert_eq!(r.feature_preservation.fraction, 1.0);
        assert_eq!(r.irregular_boundary.get(&1), Some(&4), "four corners on one quad");
        // The diagonal edge is not a feature of the quad mesh: its samples are 0.35·… away.
        let diagonal: Vec<EdgeId> = input.edges().filter(|&e| !input.is_boundary_edge(e)).collect();
        let f = feature_preservation(&quad, &input, &diagonal, 0.01);
        assert_eq!(f.within, 0);
    }

    /// The Hausdorff distance by brute force: the same samples (every vertex
    /// and [`SurfaceSamples`] of each side) against every triangle of the other.
    fn brute_force_hausdorff(quad: &QuadMesh, input: &SurfaceMesh) -> f64 {
        use crate::quad::spatial::closest_on_triangle;
        let p = input.positions();
        let input_triangles: Vec<[Vec3; 3]> = input.faces().map(|f| input.face_vertices(f).map(|v| p[v])).collect();
        let quad_triangles = quad_triangles(quad);
        let one_sided = |from: &[[Vec3; 3]], vertices: &[Vec3], to: &[[Vec3; 3]]| {
            let samples = SurfaceSamples::of(from);
            vertices.iter().chain(&samples.points).fold(0.0f64, |m, q| {
                m.max(to.iter().map(|t| (closest_on_triangle(q, t) - q).norm()).fold(f64::INFINITY, f64::min))
            })
        };
        let quad_vertices: Vec<Vec3> = quad.positions.iter().map(|&q| to_vec3(q)).collect();
        let forward = one_sided(&quad_triangles, &quad_vertices, &input_triangles);
        let backward = one_sided(&input_triangles, p.as_slice(), &quad_triangles);
        forward.max(backward)
    }

    fn as_polygons(mesh: &IndexedMesh) -> QuadMesh {
        QuadMesh { positions: mesh.positions.clone(), quads: vec![], polygons: mesh.triangles.iter().map(|t| t.to_vec()).collect() }
    }

    #[test]
    fn hausdorff_matches_brute_force_on_a_coarse_and_a_finer_sphere() {
        use crate::mesh::shapes;
        let coarse = as_polygons(&shapes::sphere(1));
        let fine = SurfaceMesh::new(&shapes::sphere(2)).unwrap();
        let fast = hausdorff_distance(&coarse, &fine);
        let slow = brute_force_hausdorff(&coarse, &fine);
        assert!(slow > 0.01, "the spheres differ: {slow}");
        assert!((fast.two_sided - slow).abs() <= 1e-12 * slow, "{} vs {slow}", fast.two_sided);
        // The dense samples see more than the vertices and centroids alone:
        // the chords of the coarse faces, deepest inside them.
        let vertices_and_centroids = {
            let quad_grid = PrimitiveGrid::triangles(quad_triangles(&coarse));
            let p = fine.positions();
            fine.faces()
                .map(|f| {
                    let [a, b, c] = fine.face_vertices(f).map(|v| p[v]);
                    [a, b, c, (a + b + c) / 3.0].iter().map(|q| DistanceWalk::over(&quad_grid).distance(q)).fold(0.0, f64::max)
                })
                .fold(0.0, f64::max)
        };
        assert!(fast.input_to_quad >= vertices_and_centroids);
    }

    #[test]
    fn hausdorff_of_a_shifted_cube_is_the_shift() {
        use crate::mesh::shapes;
        let input = SurfaceMesh::new(&shapes::cube(2)).unwrap();
        let shift = 0.05;
        let positions = (0..8).map(|i| [(i & 1) as f64 + shift, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]).collect();
        let quads = vec![[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let quad = QuadMesh { positions, quads, polygons: vec![] };
        let h = hausdorff_distance(&quad, &input);
        assert!((h.two_sided - shift).abs() < 1e-12, "{h:?}");
        assert!((h.relative - shift / 3f64.sqrt()).abs() < 1e-12, "{h:?}");
        assert!((brute_force_hausdorff(&quad, &input) - h.two_sided).abs() < 1e-12);
        let per_face = input_face_distances(&quad, &input);
        assert!((per_face.as_slice().iter().fold(0.0f64, |m, &d| m.max(d)) - h.input_to_quad).abs() < 1e-15);
    }

    #[test]
    fn samples_are_area_uniform_and_inside_their_triangle() {
        let big = [v(0.0, 0.0, 0.0), v(4.0, 0.0, 0.0), v(0.0, 4.0, 0.0)];
        let small = [v(0.0, 0.0, 1.0), v(1.0, 0.0, 1.0), v(0.0, 1.0, 1.0)];
        let samples = SurfaceSamples::of(&[big, small]);
        let (n_big, n_small) = (samples.of_triangle(0).len(), samples.of_triangle(1).len());
        let ratio = n_big as f64 / n_small as f64;
        assert!((ratio - 16.0).abs() < 0.5, "m² ∝ area (16:1): {n_big} vs {n_small}");
        assert!(n_big + n_small >= MIN_HAUSDORFF_SAMPLES * 9 / 10);
        for q in samples.of_triangle(0) {
            assert!(q.x > 0.0 && q.y > 0.0 && q.x + q.y < 4.0 && q.z == 0.0, "{q:?}");
        }
        let mean = samples.of_triangle(0).iter().sum::<Vec3>() / n_big as f64;
        assert!((mean - v(4.0 / 3.0, 4.0 / 3.0, 0.0)).norm() < 1e-9, "centroid of the samples {mean:?}");
    }

    #[test]
    fn a_lifted_flipped_quad_is_measured() {
        let input = unit_square_input();
        let lifted: Vec<[f64; 3]> = SQUARE.iter().map(|p| [p[0], p[1], 0.1]).collect();
        let quad = QuadMesh { positions: lifted, quads: vec![[0, 3, 2, 1]], polygons: vec![] };
        let r = quality_report(&quad, &input, &[]);
        assert_eq!(r.flipped_quads, 1);
        assert!((r.hausdorff.two_sided - 0.1).abs() < 1e-12);
        assert!((r.hausdorff.relative - 0.1 / 2f64.sqrt()).abs() < 1e-12);
    }
}

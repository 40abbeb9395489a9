//! Per-face factors on the grid density: sized up front from the geometry
//! ([`grid_sizing`]), then raised where a quad mesh missed the input surface
//! (refinement).
//!
//! **Up front.** The flat metric decides where the grid is stretched, but
//! not how densely a curved or crowded part needs quads. The sizing field
//! ([`crate::sizing`], [`SizingRule::quads`]) shortens the requested edge
//! length `h₀` where a quad edge would sag more than the deviation budget
//! (κh²/8 over a curve of curvature κ) and where two feature curves are
//! closer than two quads; each face's density is raised by `h₀/h`. A
//! default run takes the quads this asks for, ∫ (1/h)² dA, so a CAD part of
//! a few hundred triangles with holes and fillets gets the thousands of
//! quads its features need instead of one per input vertex (measured:
//! plate_holes.STL 352 → 1999 asked, within every bound on the first pass).
//!
//! **Refinement.** Where a quad mesh still misses the input (sampled
//! distance over the budget), a face whose distance is `d` needs its edge
//! length shrunk by `√(target/d)`: its density is raised by `√(d/target)`.
//! The factors are spread over a few rings of faces (the quad around the
//! miss is larger than one triangle) and smoothed, so the target field
//! changes gradually; the parameterization renormalizes the density
//! afterwards, so the number of quads stays and the quads elsewhere grow a
//! little.

use crate::features::Features;
use crate::mesh::{face_areas, FaceData, SurfaceMesh};
use crate::sizing::{input_sizes, SizingRule};

/// The grid's density sized up front; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct GridSizing {
    /// `h₀/h ≥ 1` per face, `h` the smallest size at its corners.
    pub factors: FaceData<f64>,
    /// The quads the field asks for: Σ_f A_f·(factor_f/h₀)², at least
    /// area/h₀².
    pub quads: f64,
}

/// Sizes the grid of `mesh` from its geometry: `edge_length` (`h₀`) where
/// nothing asks for less, shorter by the chord model within `deviation`
/// (model units) and between close feature curves.
pub fn grid_sizing(mesh: &SurfaceMesh, features: &Features, edge_length: f64, deviation: f64) -> GridSizing {
    let sizes = input_sizes(mesh, features, &SizingRule::quads(edge_length, deviation));
    let factors = FaceData::from_vec(
        mesh.faces().map(|f| edge_length / mesh.face_vertices(f).iter().map(|&v| sizes[v]).fold(edge_length, f64::min)).collect(),
    );
    let areas = face_areas(mesh.connectivity(), &mesh.edge_lengths());
    let quads = mesh.faces().map(|f| areas[f] * factors[f] * factors[f]).sum::<f64>() / (edge_length * edge_length);
    GridSizing { factors, quads }
}

/// The largest factor one pass puts on the density of a face.
pub const MAX_REFINEMENT: f64 = 1.6;
/// The largest factor over all passes (at most 6× as many quads per area).
pub const MAX_TOTAL_REFINEMENT: f64 = 2.5;
/// Rings of faces the factor of a missed face spreads over at full strength.
const SPREAD_RINGS: usize = 3;
/// Rounds of averaging with edge neighbours after spreading.
const SMOOTHING_ROUNDS: usize = 3;

/// Density factors (≥ 1, at most [`MAX_REFINEMENT`]) per face of `mesh`,
/// from `distance[f]`, how far face `f` lies from the quad mesh, and the
/// distance `target` it should stay within. All ones when no face is
/// farther than `target`.
pub fn refinement_factors(mesh: &SurfaceMesh, distance: &FaceData<f64>, target: f64) -> FaceData<f64> {
    let raw: Vec<f64> = mesh
        .faces()
        .map(|f| if distance[f] > target && target > 0.0 { (distance[f] / target).sqrt().min(MAX_REFINEMENT) } else { 1.0 })
        .collect();
    let mut factor = FaceData::from_vec(raw);
    for _ in 0..SPREAD_RINGS {
        factor = neighbourhood(mesh, &factor, f64::max);
    }
    // Each face and its edge neighbours: the same count every round.
    let counts = neighbourhood(mesh, &FaceData::from_vec(vec![1.0; mesh.face_count()]), |a, b| a + b);
    for _ in 0..SMOOTHING_ROUNDS {
        let sums = neighbourhood(mesh, &factor, |a, b| a + b);
        // Clamped: an average of equal factors can round one ulp past them.
        factor = FaceData::from_vec(mesh.faces().map(|f| (sums[f] / counts[f]).clamp(1.0, MAX_REFINEMENT)).collect());
    }
    factor
}

/// One more refinement pass: `previous` factors times those of
/// [`refinement_factors`] for the new `distance`s, at most [`MAX_TOTAL_REFINEMENT`].
pub fn refine(mesh: &SurfaceMesh, previous: &FaceData<f64>, distance: &FaceData<f64>, target: f64) -> FaceData<f64> {
    let new = refinement_factors(mesh, distance, target);
    FaceData::from_vec(mesh.faces().map(|f| (previous[f] * new[f]).min(MAX_TOTAL_REFINEMENT)).collect())
}

/// Folds `value` over every face and its edge neighbours with `combine`.
fn neighbourhood(mesh: &SurfaceMesh, value: &FaceData<f64>, combine: impl Fn(f64, f64) -> f64) -> FaceData<f64> {
    let mut out = value.clone();
    for e in mesh.edges() {
        if let (Some(a), Some(b)) = mesh.edge_faces(e) {
            let (va, vb) = (value[a], value[b]);
            out[a] = combine(out[a], vb);
            out[b] = combine(out[b], va);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{detect_features, FeatureOptions};
    use crate::mesh::{shapes, FaceId};

    fn features_of(mesh: &SurfaceMesh) -> Features {
        detect_features(mesh, &FeatureOptions::default()).unwrap()
    }

    /// Nothing bends and no curves crowd a flat square: a uniform grid of
    /// area/h₀² quads. On a unit sphere (κ = 1) quads of h₀ = 0.4 sag
    /// h₀²/8 = 0.02; within ε = 0.005 the edge is √(8ε) = 0.2, so every
    /// density factor is about 2 and the count about 4 times the uniform one.
    #[test]
    fn the_grid_count_follows_the_chord_deviation() {
        let flat = SurfaceMesh::new(&shapes::square_grid(8)).unwrap();
        let uniform = grid_sizing(&flat, &features_of(&flat), 0.1, 1e-4);
        assert!(flat.faces().all(|f| uniform.factors[f] == 1.0));
        assert!((uniform.quads - 1.0 / 0.01).abs() < 1e-9, "{}", uniform.quads);

        let sphere = SurfaceMesh::new(&shapes::sphere(4)).unwrap();
        let (h, eps) = (0.4, 0.005);
        let sized = grid_sizing(&sphere, &features_of(&sphere), h, eps);
        for f in sphere.faces() {
            assert!((sized.factors[f] / 2.0 - 1.0).abs() < 0.25, "face {f:?}: factor {}", sized.factors[f]);
        }
        let area: f64 = face_areas(sphere.connectivity(), &sphere.edge_lengths()).as_slice().iter().sum();
        let ratio = sized.quads / (area / (h * h));
        assert!((ratio / 4.0 - 1.0).abs() < 0.5, "{ratio}");
        // A looser budget leaves the uniform grid.
        let loose = grid_sizing(&sphere, &features_of(&sphere), h, 0.1);
        assert!(sphere.faces().all(|f| loose.factors[f] == 1.0));
    }

    /// One face missed by 4× the target: its factor is √4 = 2 capped at the
    /// maximum before smoothing, its neighbours get most of it, far faces
    /// none, and every factor is in [1, MAX_REFINEMENT].
    #[test]
    fn a_missed_face_raises_the_density_around_it_only() {
        let mesh = SurfaceMesh::new(&shapes::square_grid(16)).unwrap();
        let missed = FaceId(0);
        let distance = FaceData::from_vec(mesh.faces().map(|f| if f == missed { 4.0 } else { 0.5 }).collect());
        let factor = refinement_factors(&mesh, &distance, 1.0);
        let (lo, hi) = mesh.faces().fold((f64::INFINITY, 0.0f64), |(lo, hi), f| (lo.min(factor[f]), hi.max(factor[f])));
        assert!(lo >= 1.0 && hi <= MAX_REFINEMENT, "factors in [{lo}, {hi}]");
        assert!(factor[missed] > 1.4, "{}", factor[missed]);
        let far = mesh.faces().filter(|&f| factor[f] == 1.0).count();
        assert!(far > mesh.face_count() / 2, "{far} of {} faces untouched", mesh.face_count());
        let none = refinement_factors(&mesh, &FaceData::from_vec(vec![0.5; mesh.face_count()]), 1.0);
        assert!(mesh.faces().all(|f| none[f] == 1.0));
    }
}

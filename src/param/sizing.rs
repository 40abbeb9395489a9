//! Local grid refinement: per-face factors on the grid density, from where
//! a first quad mesh missed the input surface.
//!
//! The density of the integer grid follows the flat metric (`e^{u}`, see
//! the [module docs](super)), which knows nothing of how sharply the surface
//! bends: a thin tail or a small bump can fall between grid lines, and the
//! quads then cut across it (sampled Hausdorff distance over 1% of the
//! bounding-box diagonal on bunny, fertility and spot at the default
//! density). A quad of edge `h` over a surface of curvature `κ` deviates
//! from it by about `κh²/8`, so a face whose distance to the quad mesh is
//! `d` needs its edge length shrunk by `√(target/d)`: its density is raised
//! by `√(d/target)`. The factors are spread over a few rings of faces (the
//! quad around the miss is larger than one triangle) and smoothed, so the
//! target field changes gradually; the parameterization renormalizes the
//! density afterwards, so the number of quads stays the requested one and
//! the quads elsewhere grow a little.

use crate::mesh::{FaceData, SurfaceMesh};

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
    use crate::mesh::{shapes, FaceId};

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

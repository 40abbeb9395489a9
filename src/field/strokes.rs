//! Orientation strokes: polylines drawn in space near the surface that the
//! cross field should follow ([`super::FieldOptions::strokes`]).
//!
//! A stroke is projected onto the surface by closest points
//! ([`PrimitiveGrid`] over the faces). Each segment a → b is walked in steps
//! of [`STEP_FRACTION`] of the smallest altitude of the face the current
//! point projects onto, so the projected path cannot jump over a face of
//! ordinary shape (it could only miss the tip of a corner it clips); never
//! less than [`MIN_STEP_FRACTION`] of the mean step (needles). Every
//! sample gives the face it lands on the segment's direction d = (b − a)/|b − a|
//! projected into the face's tangent plane, w = (d·e1) + i(d·e2) in the frame
//! of [`super::face_frames`], as the 4th power w⁴/|w|³ = |w|·e^{4iφ} (the
//! power representation of the field, Knöppel et al. 2013 §6; a stroke
//! and the stroke turned by 90° are the same cross). A face crossed by
//! several samples, strokes or passes takes the length-weighted mean
//!
//!   t̂_f = Σ_s ℓ_s |w_s| e^{4iφ_s} / Σ_s ℓ_s,
//!
//! so |t̂_f| ≤ 1: 1 where every crossing agrees and lies in the tangent
//! plane, less where they disagree (crossings 45° apart cancel) or where
//! the stroke runs steeply into the surface, and the soft term
//! λ_s (A_f/Ā)|z_f − t̂_f|² ([`super::solve`]) pulls such faces less.
//!
//! A point farther than [`OFF_SURFACE_FRACTION`] of the bounding-box
//! diagonal from the surface is an error for the whole input
//! ([`check_strokes`]); inside the field of one component such samples are
//! skipped, since a stroke on one part of a multi-part file is far from
//! the others.

use crate::error::Error;
use crate::mesh::{FaceData, FaceId, SurfaceMesh, Vec3};
use crate::quad::PrimitiveGrid;
use nalgebra::Complex;

/// Largest distance from a stroke point to the surface, as a fraction of
/// the bounding-box diagonal: farther, it is [`Error::StrokeOffSurface`].
pub const OFF_SURFACE_FRACTION: f64 = 0.05;

/// Sampling step along a stroke, as a fraction of the smallest altitude of
/// the face under the current point: below 1, consecutive samples on a
/// straight projected path fall in the same or adjacent faces.
const STEP_FRACTION: f64 = 0.5;
/// Smallest step, as a fraction of the mean step over the faces: a needle
/// lying along the stroke would otherwise stall the walk in steps of its
/// tiny altitude.
const MIN_STEP_FRACTION: f64 = 1.0 / 16.0;

/// Checks the strokes' shapes (at least 2 points each, finite coordinates)
/// and that every point is within [`OFF_SURFACE_FRACTION`] of the
/// bounding-box diagonal of `mesh` (the whole input: call it before the
/// mesh is split into components).
///
/// # Errors
/// [`Error::InvalidOption`] (`strokes`) for a stroke of fewer than 2 points
/// or a non-finite coordinate; [`Error::StrokeOffSurface`] for the first
/// point too far from the surface.
pub fn check_strokes(mesh: &SurfaceMesh, strokes: &[Vec<[f64; 3]>]) -> Result<(), Error> {
    check_shapes(strokes)?;
    if strokes.is_empty() {
        return Ok(());
    }
    let surface = SurfaceGrid::new(mesh);
    for (s, stroke) in strokes.iter().enumerate() {
        for (i, p) in stroke.iter().enumerate() {
            let distance = surface.grid.closest(&Vec3::from(*p)).map_or(f64::INFINITY, |c| c.distance);
            if distance > surface.tolerance {
                return Err(Error::StrokeOffSurface { stroke: s, point: i, distance, tolerance: surface.tolerance });
            }
        }
    }
    Ok(())
}

/// The shape checks of [`check_strokes`] alone (no mesh needed).
///
/// # Errors
/// [`Error::InvalidOption`] naming the stroke (and point) at fault.
pub(crate) fn check_shapes(strokes: &[Vec<[f64; 3]>]) -> Result<(), Error> {
    for (s, stroke) in strokes.iter().enumerate() {
        if stroke.len() < 2 {
            return Err(Error::invalid_option(
                "strokes",
                format!("stroke {s} has {} point(s); a stroke needs at least 2", stroke.len()),
            ));
        }
        if let Some(i) = stroke.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(Error::invalid_option("strokes", format!("stroke {s}, point {i}: non-finite coordinate")));
        }
    }
    Ok(())
}

/// Parses a strokes file: one polyline per line as `x y z x y z …`
/// (whitespace-separated numbers, a multiple of 3, at least 2 points);
/// blank lines and lines starting with `#` are skipped.
///
/// # Errors
/// [`Error::InvalidOption`] (`strokes`) naming the first malformed line
/// (1-based).
pub fn parse_strokes(text: &str) -> Result<Vec<Vec<[f64; 3]>>, Error> {
    let mut strokes = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |why: &str| Error::invalid_option("strokes", format!("line {}: {why}", number + 1));
        let values: Vec<f64> = line
            .split_whitespace()
            .map(|field| field.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(|| bad("expected finite numbers \"x y z x y z …\""))?;
        if !values.len().is_multiple_of(3) || values.len() < 6 {
            return Err(bad(&format!("expected at least two points of 3 coordinates, found {} numbers", values.len())));
        }
        strokes.push(values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect());
    }
    Ok(strokes)
}

/// The faces of a mesh in a closest-point grid, with the distance beyond
/// which a stroke point is off the surface.
struct SurfaceGrid {
    grid: PrimitiveGrid,
    tolerance: f64,
}

impl SurfaceGrid {
    /// Triangle `k` of the grid is face `FaceId(k)`.
    fn new(mesh: &SurfaceMesh) -> Self {
        let grid = PrimitiveGrid::triangles(mesh.face_triangles());
        SurfaceGrid { grid, tolerance: OFF_SURFACE_FRACTION * mesh.bbox_diagonal() }
    }
}

/// Per face: the mean 4-power stroke target t̂_f of the [module docs](self),
/// or `None` where no stroke sample lands. Samples farther than the
/// tolerance from `mesh` are skipped; the strokes' shapes are assumed
/// checked ([`check_shapes`]).
pub(crate) fn stroke_targets(
    mesh: &SurfaceMesh,
    frames: &FaceData<[Vec3; 2]>,
    strokes: &[Vec<[f64; 3]>],
) -> FaceData<Option<Complex<f64>>> {
    let mut sum = FaceData::filled(mesh.face_count(), Complex::new(0.0, 0.0));
    let mut length = FaceData::filled(mesh.face_count(), 0.0);
    if strokes.is_empty() {
        return FaceData::filled(mesh.face_count(), None);
    }
    let surface = SurfaceGrid::new(mesh);
    let step = step_lengths(mesh);
    let mean_step = step.as_slice().iter().sum::<f64>() / step.len().max(1) as f64;
    let min_step = MIN_STEP_FRACTION * mean_step;
    for stroke in strokes {
        for pair in stroke.windows(2) {
            let (a, b) = (Vec3::from(pair[0]), Vec3::from(pair[1]));
            let chord = (b - a).norm();
            let Some(d) = (b - a).try_normalize(0.0) else { continue };
            let mut t = 0.0;
            while t < chord {
                let Some(closest) = surface.grid.closest(&(a + d * t)) else { break };
                let on_surface = closest.distance <= surface.tolerance;
                // Off this component the distance to it is 1-Lipschitz along
                // the stroke: the next (distance − tolerance) cannot be within
                // the tolerance, so skip it (a stroke on another component).
                let rest = chord - t;
                let advance = match on_surface {
                    true => step[FaceId(closest.index as u32)],
                    false => closest.distance - surface.tolerance,
                }
                .max(min_step);
                if on_surface {
                    let f = FaceId(closest.index as u32);
                    let [e1, e2] = frames[f];
                    let w = Complex::new(d.dot(&e1), d.dot(&e2));
                    let norm = w.norm();
                    if norm > 0.0 {
                        // |w|·e^{4iφ} = w⁴/|w|³.
                        sum[f] += w.powi(4) / (norm * norm * norm) * advance.min(rest);
                    }
                    length[f] += advance.min(rest);
                }
                // Exactly `chord` at the end, so rounding cannot add a step.
                t = if advance >= rest { chord } else { t + advance };
            }
        }
    }
    FaceData::from_vec(
        mesh.faces().map(|f| (length[f] > 0.0).then(|| sum[f] / length[f])).collect(),
    )
}

/// Per face: [`STEP_FRACTION`] of its smallest altitude, 2A / longest edge.
fn step_lengths(mesh: &SurfaceMesh) -> FaceData<f64> {
    let p = mesh.positions();
    FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let [a, b, c] = mesh.face_vertices(f).map(|v| p[v]);
                let double_area = (b - a).cross(&(c - a)).norm();
                let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
                STEP_FRACTION * double_area / longest
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{shapes, SurfaceMesh};

    #[test]
    fn parses_polylines_and_names_the_bad_line() {
        let strokes = parse_strokes("# two strokes\n0 0 0 1 0 0\n\n  0 1 0 0 1 1 0 2 2\n").unwrap();
        assert_eq!(strokes, vec![vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], vec![[0.0, 1.0, 0.0], [0.0, 1.0, 1.0], [0.0, 2.0, 2.0]]]);
        for bad in ["0 0 0 1 0\n", "0 0 0\n", "0 0 0 1 x 0\n", "0 0 0 1 NaN 0\n"] {
            let e = parse_strokes(&format!("# ok\n{bad}")).unwrap_err();
            assert_eq!(e.code(), "invalid_option");
            assert!(e.to_string().contains("line 2"), "{e}");
        }
    }

    #[test]
    fn a_straight_stroke_on_a_plane_marks_the_faces_it_crosses() {
        // The unit square grid in z = 0, a stroke along y = 0.3 slightly above it.
        let mesh = SurfaceMesh::new(&shapes::square_grid(8)).unwrap();
        let frames = super::super::face_frames(&mesh);
        let targets = stroke_targets(&mesh, &frames, &[vec![[0.0, 0.3, 0.01], [1.0, 0.3, 0.01]]]);
        let p = mesh.positions();
        for f in mesh.faces() {
            let ys = mesh.face_vertices(f).map(|v| p[v].y);
            let crossed = ys.iter().cloned().fold(f64::INFINITY, f64::min) < 0.3
                && ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max) > 0.3;
            match targets[f] {
                Some(t) => {
                    assert!(crossed, "face {f} is not under the stroke");
                    // The x axis in the face frame, to the 4th power.
                    let [e1, e2] = frames[f];
                    let expected = Complex::new(e1.x, e2.x).powi(4);
                    assert!((t - expected).norm() < 1e-9, "face {f}: {t} vs {expected}");
                }
                None => assert!(!crossed, "face {f} under the stroke was missed"),
            }
        }
    }
}

//! Local relaxation of badly shaped quads: the quads a residual fold of the
//! map leaves near cones (reflex corners, scaled Jacobian ≤ 0) are mended
//! by moving their free vertices, one at a time, and only when the worst
//! scaled Jacobian around that vertex gets better. A free vertex tries two
//! targets, the average of its neighbours and the corner that would make
//! each of its quads a parallelogram (which straightens a flat or reflex
//! corner that the average leaves in place), each at full, half and quarter
//! length, and takes the best of the six, projected back onto the input.
//!
//! Because a move is accepted only if it improves the worst incident quad
//! (a quad turned against the input's normal counting as worst of all, with
//! the same test as the quality report's flipped quads), the minimum scaled
//! Jacobian of the region never decreases. Vertices on a feature or boundary
//! line only slide along it (projected back onto the input's feature edges),
//! and feature corners never move, so the features the extraction placed on
//! quad edges stay there.

use super::report::{input_grid, quad_normal, scaled_jacobian};
use super::spatial::PrimitiveGrid;
use super::QuadMesh;
use crate::mesh::{SurfaceMesh, Vec3};

/// Quads below this scaled Jacobian are relaxed.
const RELAX_BELOW: f64 = 0.3;
/// Rings of quads around them whose vertices may move too.
const RELAX_RINGS: usize = 2;
/// Gauss–Seidel sweeps over the region.
const RELAX_SWEEPS: usize = 30;
/// A move must raise the worst scaled Jacobian around its vertex by this
/// much (smaller gains would keep all sweeps busy for nothing visible).
const MIN_GAIN: f64 = 1e-4;

/// What [`relax_bad_quads`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Relaxation {
    /// Quads below the threshold before.
    pub bad_before: usize,
    /// Quads below the threshold after.
    pub bad_after: usize,
    /// Accepted vertex moves.
    pub moves: usize,
}

/// How a vertex may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Freedom {
    /// Not at all (a feature corner, a vertex of a non-quad face).
    Fixed,
    /// Along the feature (or boundary) line through it, whose quad edges
    /// join it to these two neighbours.
    Line([u32; 2]),
    /// Anywhere on the surface.
    Free,
}

/// Relaxes the quads of `mesh` with a scaled Jacobian below 0.3 (see the
/// module docs). `freedom[v]` says how vertex `v` may move; `input` is the
/// surface free vertices are projected on, `feature_segments` the input's
/// feature (and boundary) edges that line vertices are projected on.
pub fn relax_bad_quads(mesh: &mut QuadMesh, input: &SurfaceMesh, freedom: &[Freedom], feature_segments: Vec<[Vec3; 2]>) -> Relaxation {
    let fixed: Vec<bool> = freedom.iter().map(|f| *f == Freedom::Fixed).collect();
    let sj = |positions: &[[f64; 3]], q: &[u32; 4]| scaled_jacobian(&q.map(|v| Vec3::from(positions[v as usize])));
    let bad: Vec<usize> = (0..mesh.quads.len()).filter(|&i| sj(&mesh.positions, &mesh.quads[i]) < RELAX_BELOW).collect();
    let mut stats = Relaxation { bad_before: bad.len(), ..Default::default() };
    if bad.is_empty() {
        return stats;
    }
    let n = mesh.positions.len();
    let mut quads_of: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (i, q) in mesh.quads.iter().enumerate() {
        for &v in q {
            quads_of[v as usize].push(i as u32);
        }
    }
    // Region: the bad quads grown by RELAX_RINGS rings through shared vertices.
    let mut in_region = vec![false; mesh.quads.len()];
    let mut frontier = bad.clone();
    for &i in &bad {
        in_region[i] = true;
    }
    for _ in 0..RELAX_RINGS {
        let mut next = Vec::new();
        for &i in &frontier {
            for &v in &mesh.quads[i] {
                for &j in &quads_of[v as usize] {
                    if !in_region[j as usize] {
                        in_region[j as usize] = true;
                        next.push(j as usize);
                    }
                }
            }
        }
        frontier = next;
    }
    let mut movable: Vec<u32> = Vec::new();
    let mut seen = vec![false; n];
    for (i, q) in mesh.quads.iter().enumerate() {
        if !in_region[i] {
            continue;
        }
        for &v in q {
            // Only vertices whose whole star is quads (no polygon, no boundary).
            if !seen[v as usize] && !fixed[v as usize] {
                seen[v as usize] = true;
                movable.push(v);
            }
        }
    }
    let surface = input_grid(input);
    let normals = input.face_normals();
    let lines = PrimitiveGrid::segments(feature_segments);
    // A quad turned against the input's normal where it lies counts as worst
    // of all (its own scaled Jacobian cannot tell). "Where it lies" is the
    // input triangle closest to its centroid, as in the quality report, so a
    // move the relaxation accepts never shows up there as a flipped quad.
    // Candidates are compared against each quad's triangle before the move
    // (cached: a closest-point query per candidate and quad would dominate
    // the extraction); the move taken is then checked against the triangles
    // its quads lie over after it.
    let facing_triangle = |positions: &[[f64; 3]], i: u32| {
        let corners = mesh.quads[i as usize].map(|v| Vec3::from(positions[v as usize]));
        surface.closest(&(corners.iter().sum::<Vec3>() / 4.0)).map(|hit| hit.index)
    };
    let mut under: Vec<Option<usize>> =
        (0..mesh.quads.len()).map(|i| if in_region[i] { facing_triangle(&mesh.positions, i as u32) } else { None }).collect();
    let faces_input = |positions: &[[f64; 3]], i: u32, triangle: Option<usize>| {
        let corners = mesh.quads[i as usize].map(|v| Vec3::from(positions[v as usize]));
        triangle.is_none_or(|t| quad_normal(&corners).dot(&normals.as_slice()[t]) > 0.0)
    };
    let quality = |positions: &[[f64; 3]], under: &[Option<usize>], i: u32| {
        if !faces_input(positions, i, under[i as usize]) {
            return -2.0;
        }
        sj(positions, &mesh.quads[i as usize])
    };
    let worst = |positions: &[[f64; 3]], under: &[Option<usize>], v: u32| {
        quads_of[v as usize].iter().map(|&i| quality(positions, under, i)).fold(f64::INFINITY, f64::min)
    };
    for _ in 0..RELAX_SWEEPS {
        let mut moved = false;
        for &v in &movable {
            let position = |w: u32| Vec3::from(mesh.positions[w as usize]);
            let here = position(v);
            // How far a line vertex may land from where it aims before the
            // nearest feature edge counts as another line's.
            let line_slack = match freedom[v as usize] {
                Freedom::Line([a, b]) => 0.25 * (position(a) - position(b)).norm(),
                _ => 0.0,
            };
            // Where v could go: for a line vertex one point on its line, for
            // a free vertex two (see `free_targets`), each tried at full,
            // half and quarter length.
            let targets: Vec<Vec3> = match freedom[v as usize] {
                Freedom::Fixed => continue,
                // Along the line: the midpoint of its two line neighbours, on
                // the input's feature edges, if that is not a jump elsewhere.
                Freedom::Line([a, b]) => {
                    let middle = (position(a) + position(b)) / 2.0;
                    match lines.closest(&middle) {
                        Some(hit) if (hit.point - middle).norm() <= line_slack => vec![hit.point],
                        _ => continue,
                    }
                }
                Freedom::Free => free_targets(&mesh.quads, &quads_of[v as usize], v, &position),
            };
            let before = worst(&mesh.positions, &under, v);
            let old = mesh.positions[v as usize];
            let mut best = (before + MIN_GAIN, None);
            // Where v's first quad lies: a hint for the closest-point queries of its candidates.
            let near_triangle = quads_of[v as usize].first().and_then(|&q| under[q as usize]);
            for target in targets {
                for step in [1.0, 0.5, 0.25] {
                    let aim = here + (target - here) * step;
                    let p = match freedom[v as usize] {
                        // Between two points of a feature line is not on it
                        // where the line bends: back onto it, unless the
                        // nearest feature edge is another line's.
                        Freedom::Line(_) => match lines.closest(&aim) {
                            Some(hit) if (hit.point - aim).norm() <= line_slack => hit.point,
                            _ => continue,
                        },
                        // Farther from the surface than the move is long: the
                        // nearest point is on another sheet of a thin part.
                        _ => match surface.closest_near(&aim, near_triangle) {
                            Some(hit) if (hit.point - aim).norm() <= (aim - here).norm() => hit.point,
                            _ => continue,
                        },
                    };
                    mesh.positions[v as usize] = [p.x, p.y, p.z];
                    let after = worst(&mesh.positions, &under, v);
                    if after > best.0 {
                        best = (after, Some(mesh.positions[v as usize]));
                    }
                }
            }
            mesh.positions[v as usize] = old;
            let Some(p) = best.1 else { continue };
            mesh.positions[v as usize] = p;
            let moved_under: Vec<(u32, Option<usize>)> =
                quads_of[v as usize].iter().map(|&i| (i, facing_triangle(&mesh.positions, i))).collect();
            if moved_under.iter().all(|&(i, t)| faces_input(&mesh.positions, i, t)) {
                for (i, t) in moved_under {
                    under[i as usize] = t;
                }
                stats.moves += 1;
                moved = true;
            } else {
                mesh.positions[v as usize] = old;
            }
        }
        if !moved {
            break;
        }
    }
    stats.bad_after = mesh.quads.iter().filter(|q| sj(&mesh.positions, q) < RELAX_BELOW).count();
    stats
}

/// Two places a free vertex `v` (corner of the quads `star`) could move to:
/// the umbrella, the mean of its neighbours along quad edges (smooths sizes),
/// and the mean over its quads `(v, a, x, b)` of `a + b − x`, the corner
/// that would make each quad a parallelogram (straightens a quad with a
/// flat or reflex corner at `v`, which the umbrella can leave in place).
/// Neither is on the surface yet.
fn free_targets(quads: &[[u32; 4]], star: &[u32], v: u32, position: &impl Fn(u32) -> Vec3) -> Vec<Vec3> {
    if star.is_empty() {
        return Vec::new();
    }
    let (mut umbrella, mut parallelogram) = (Vec3::zeros(), Vec3::zeros());
    for &i in star {
        let q = quads[i as usize];
        let k = q.iter().position(|&w| w == v).expect("v is a corner");
        let (a, x, b) = (position(q[(k + 1) % 4]), position(q[(k + 2) % 4]), position(q[(k + 3) % 4]));
        umbrella += a + b;
        parallelogram += a + b - x;
    }
    let count = star.len() as f64;
    vec![umbrella / (2.0 * count), parallelogram / count]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    /// Vertex `(x, y)` of the 5 × 5 grid of [`grid`].
    fn v(x: u32, y: u32) -> u32 {
        y * 5 + x
    }

    /// A 4×4 quad grid on the unit square (the input: a triangulated unit
    /// square) with vertex `(x, y)` moved to `moved`.
    fn grid((x, y): (u32, u32), moved: [f64; 3]) -> (SurfaceMesh, QuadMesh) {
        let input = SurfaceMesh::new(&shapes::square_grid(8)).unwrap();
        let mut positions: Vec<[f64; 3]> = (0..25).map(|i| [(i % 5) as f64 / 4.0, (i / 5) as f64 / 4.0, 0.0]).collect();
        positions[v(x, y) as usize] = moved;
        let quads = (0..4).flat_map(|y| (0..4).map(move |x| [v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)])).collect();
        (input, QuadMesh { positions, quads, polygons: Vec::new() })
    }

    fn min_scaled_jacobian(mesh: &QuadMesh) -> f64 {
        mesh.quads.iter().map(|q| scaled_jacobian(&q.map(|w| Vec3::from(mesh.positions[w as usize])))).fold(1.0, f64::min)
    }

    /// The centre vertex dragged across a neighbour: the relaxation must
    /// make every quad good again without moving the fixed boundary.
    #[test]
    fn a_dragged_vertex_is_relaxed_back() {
        let (input, mut mesh) = grid((2, 2), [0.8, 0.55, 0.0]);
        let fixed: Vec<bool> = (0..25).map(|i| i % 5 == 0 || i % 5 == 4 || i / 5 == 0 || i / 5 == 4).collect();
        let freedom: Vec<Freedom> = fixed.iter().map(|&f| if f { Freedom::Fixed } else { Freedom::Free }).collect();
        let boundary_before: Vec<[f64; 3]> = (0..25).filter(|&i| fixed[i]).map(|i| mesh.positions[i]).collect();
        let stats = relax_bad_quads(&mut mesh, &input, &freedom, Vec::new());
        assert!(stats.bad_before > 0 && stats.moves > 0);
        assert_eq!(stats.bad_after, 0, "{stats:?}");
        let boundary_after: Vec<[f64; 3]> = (0..25).filter(|&i| fixed[i]).map(|i| mesh.positions[i]).collect();
        assert_eq!(boundary_before, boundary_after);
    }

    /// A boundary vertex dragged along its boundary line slides back along
    /// it (and stays on it): its neighbours on the line pull it to the middle.
    #[test]
    fn a_line_vertex_slides_along_its_line() {
        let (input, mut mesh) = grid((2, 0), [0.8, 0.0, 0.0]);
        let mut freedom = vec![Freedom::Fixed; 25];
        freedom[v(2, 0) as usize] = Freedom::Line([v(1, 0), v(3, 0)]);
        let bottom = vec![[Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0)]];
        let before = min_scaled_jacobian(&mesh);
        relax_bad_quads(&mut mesh, &input, &freedom, bottom);
        let after = min_scaled_jacobian(&mesh);
        let p = mesh.positions[v(2, 0) as usize];
        assert!(after > before, "{before} -> {after}");
        assert!(p[1].abs() < 1e-12 && p[2].abs() < 1e-12 && p[0] < 0.75, "{p:?}");
    }
}

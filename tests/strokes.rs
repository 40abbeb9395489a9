//! Orientation strokes (`FieldOptions::strokes`): the acceptance
//! check — a closed stroke along a great circle of a sphere, tilted against
//! the mesh (plane normal (1,1,1)/√3) and 1% off the surface, bends the
//! cross field and the quads to it — and the errors of a bad stroke.

mod common;

use ricciquad::features::{detect_features, FeatureOptions};
use ricciquad::field::{check_strokes, compute_cross_field, cross_directions, FieldOptions};
use ricciquad::mesh::{shapes, SurfaceMesh, Vec3};
use ricciquad::pipeline::{remesh, RemeshOptions};
use ricciquad::Error;

/// The acceptance bound: median angle between the stroke and the nearest
/// cross (or quad edge) direction near it.
const MAX_MEDIAN_DEGREES: f64 = 8.0;
/// "Near": within this fraction of the radius of the stroke's circle.
const BAND: f64 = 0.1;

/// A circle about the origin: its plane's unit normal and its radius.
struct Circle {
    normal: Vec3,
    radius: f64,
}

impl Circle {
    /// The great circle of a sphere of `radius` in the plane with normal (1,1,1)/√3.
    fn tilted(radius: f64) -> Self {
        Circle { normal: Vec3::new(1.0, 1.0, 1.0).normalize(), radius }
    }

    /// The circle as a closed polyline of `n` segments, `lift` (a fraction
    /// of the radius) outside it.
    fn stroke(&self, n: usize, lift: f64) -> Vec<[f64; 3]> {
        let u = Vec3::new(1.0, -1.0, 0.0).normalize();
        let v = self.normal.cross(&u);
        (0..=n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                let p = (u * a.cos() + v * a.sin()) * self.radius * (1.0 + lift);
                [p.x, p.y, p.z]
            })
            .collect()
    }

    /// Distance from `p` to the circle.
    fn distance(&self, p: &Vec3) -> f64 {
        let h = p.dot(&self.normal);
        let r = (p - self.normal * h).norm();
        (h * h + (r - self.radius).powi(2)).sqrt()
    }

    /// The circle's unit tangent at its point nearest `p`.
    fn tangent(&self, p: &Vec3) -> Vec3 {
        self.normal.cross(&(p - self.normal * p.dot(&self.normal))).normalize()
    }
}

/// The angle in degrees, in [0°, 45°], between direction `d` and the
/// nearest direction of the cross spanned by `t` and its quarter turn,
/// both projected into the plane with unit normal `n`.
fn cross_angle(d: &Vec3, t: &Vec3, n: &Vec3) -> f64 {
    let (d, t) = ((d - n * d.dot(n)).normalize(), (t - n * t.dot(n)).normalize());
    let a = d.dot(&t).abs().min(1.0).acos().to_degrees();
    a.min(90.0 - a)
}

fn median(mut values: Vec<f64>) -> f64 {
    assert!(!values.is_empty(), "nothing to take the median of");
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Median angle between the stroke and the field's crosses on the faces
/// whose centroid is within the band around the circle.
fn field_median(mesh: &SurfaceMesh, circle: &Circle, options: &FieldOptions) -> f64 {
    let features = detect_features(mesh, &FeatureOptions::default()).unwrap();
    let field = compute_cross_field(mesh, &features, options).unwrap();
    let directions = cross_directions(mesh, &field);
    let (p, normals) = (mesh.positions(), mesh.face_normals());
    let angles = mesh
        .faces()
        .filter_map(|f| {
            let c = mesh.face_vertices(f).iter().map(|&v| p[v]).sum::<Vec3>() / 3.0;
            (circle.distance(&c) < BAND * circle.radius)
                .then(|| cross_angle(&directions[f], &circle.tangent(&c), &normals[f]))
        })
        .collect();
    median(angles)
}

#[test]
fn the_field_follows_a_great_circle_stroke() {
    let mesh = SurfaceMesh::new(&shapes::sphere(4)).unwrap();
    let circle = Circle::tilted(1.0);
    let stroke = circle.stroke(256, 0.01);
    let without = field_median(&mesh, &circle, &FieldOptions::default());
    let with = field_median(&mesh, &circle, &FieldOptions::default().with_strokes(vec![stroke]));
    println!("generated sphere, {} faces: median stroke-to-cross angle {with:.2}° with the stroke, {without:.2}° without", mesh.face_count());
    assert!(with < MAX_MEDIAN_DEGREES, "with the stroke: {with:.2}°");
    assert!(without > 2.0 * MAX_MEDIAN_DEGREES, "without the stroke: {without:.2}°");
}

/// Median angle between the stroke and the quad edges whose midpoint is
/// within the band around the circle.
fn quad_median(mesh: &SurfaceMesh, circle: &Circle, options: &RemeshOptions) -> f64 {
    let result = remesh(mesh, options, &mut |_| {}).unwrap();
    let quads = &result.quad_mesh;
    let p = |i: u32| Vec3::from(quads.positions[i as usize]);
    let mut edges: Vec<(u32, u32)> =
        quads.quads.iter().flat_map(|q| (0..4).map(move |k| (q[k].min(q[(k + 1) % 4]), q[k].max(q[(k + 1) % 4])))).collect();
    edges.sort_unstable();
    edges.dedup();
    let angles = edges
        .iter()
        .filter_map(|&(a, b)| {
            let m = (p(a) + p(b)) / 2.0;
            (circle.distance(&m) < BAND * circle.radius)
                .then(|| cross_angle(&(p(b) - p(a)), &circle.tangent(&m), &m.normalize()))
        })
        .collect();
    median(angles)
}

#[test]
fn the_quads_follow_a_great_circle_stroke() {
    let Some(mesh) = common::load_shared("sphere.obj") else { return };
    let circle = Circle::tilted(0.7);
    let mut options = RemeshOptions::default();
    options.param = options.param.with_target_faces(1500);
    let without = quad_median(&mesh, &circle, &options);
    options.field = options.field.with_strokes(vec![circle.stroke(256, 0.01)]);
    let with = quad_median(&mesh, &circle, &options);
    println!("sphere.obj, 1500 quads: median stroke-to-quad-edge angle {with:.2}° with the stroke, {without:.2}° without");
    assert!(with < MAX_MEDIAN_DEGREES, "with the stroke: {with:.2}°");
}

#[test]
fn a_stroke_off_the_surface_or_too_short_is_rejected() {
    let mesh = SurfaceMesh::new(&shapes::sphere(3)).unwrap();
    let diagonal = mesh.bbox_diagonal();
    let circle = Circle::tilted(1.0);
    let mut far = circle.stroke(64, 0.0);
    far[7] = (Vec3::from(far[7]) * (1.0 + 0.1 * diagonal)).into();
    let on = circle.stroke(64, 0.01);
    check_strokes(&mesh, std::slice::from_ref(&on)).unwrap();
    match check_strokes(&mesh, &[on.clone(), far.clone()]) {
        Err(e @ Error::StrokeOffSurface { stroke: 1, point: 7, .. }) => {
            assert_eq!(e.code(), "stroke_off_surface");
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains("stroke 1, point 7"), "{e}");
        }
        other => panic!("expected stroke_off_surface at stroke 1, point 7, got {other:?}"),
    }
    let mut options = RemeshOptions::default();
    options.field = options.field.with_strokes(vec![far]);
    assert_eq!(remesh(&mesh, &options, &mut |_| {}).err().map(|e| e.code()), Some("stroke_off_surface"));

    let features = detect_features(&mesh, &FeatureOptions::default()).unwrap();
    for bad in [vec![on[0]], vec![on[0], [f64::NAN, 0.0, 0.0]]] {
        assert_eq!(check_strokes(&mesh, std::slice::from_ref(&bad)).unwrap_err().code(), "invalid_option");
        let options = FieldOptions::default().with_strokes(vec![bad]);
        assert_eq!(compute_cross_field(&mesh, &features, &options).unwrap_err().code(), "invalid_option");
    }
    let options = FieldOptions::default().with_strokes(vec![on]).with_stroke_weight(-1.0);
    assert_eq!(compute_cross_field(&mesh, &features, &options).unwrap_err().code(), "invalid_option");
}

#[test]
fn a_stroke_near_one_component_is_ignored_by_the_other() {
    // Two unit spheres 4 apart: the stroke on the first is far from the second.
    let a = shapes::sphere(3);
    let b = shapes::transformed(&a, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [4.0, 0.0, 0.0]);
    let both = SurfaceMesh::new(&shapes::concatenate(&[a, b.clone()])).unwrap();
    let stroke = Circle::tilted(1.0).stroke(64, 0.01);
    check_strokes(&both, std::slice::from_ref(&stroke)).unwrap();
    let second = SurfaceMesh::new(&b).unwrap();
    let features = detect_features(&second, &FeatureOptions::default()).unwrap();
    let plain = compute_cross_field(&second, &features, &FieldOptions::default()).unwrap();
    let stroked = compute_cross_field(&second, &features, &FieldOptions::default().with_strokes(vec![stroke])).unwrap();
    assert_eq!(plain, stroked);
}

/// Median angle between the diagonal x = y of the cube's top face and the
/// field's crosses on the top faces within `BAND` of it.
fn cube_top_median(mesh: &SurfaceMesh, field: &ricciquad::field::CrossField) -> f64 {
    let diagonal = Vec3::new(1.0, 1.0, 0.0).normalize();
    let directions = cross_directions(mesh, field);
    let (p, normals) = (mesh.positions(), mesh.face_normals());
    let angles = mesh
        .faces()
        .filter_map(|f| {
            let c = mesh.face_vertices(f).iter().map(|&v| p[v]).sum::<Vec3>() / 3.0;
            let near = (c.z - 1.0).abs() < 1e-9 && ((c.x - c.y) / 2f64.sqrt()).abs() < BAND;
            near.then(|| cross_angle(&directions[f], &diagonal, &normals[f]))
        })
        .collect();
    median(angles)
}

/// Where the stroke fights the features (the diagonal of a cube face, 45°
/// from the edges the field is fixed to), it wins inside the face from the
/// default weight on, while the faces on the edges keep their hard
/// constraint. The weights printed are what the default was chosen from.
#[test]
fn a_diagonal_stroke_turns_the_field_of_a_cube_face_and_hard_faces_keep_theirs() {
    let mesh = SurfaceMesh::new(&shapes::cube(12)).unwrap();
    let features = detect_features(&mesh, &FeatureOptions::default()).unwrap();
    // Corner to corner, 1% above the face: it runs over faces fixed to the edges too.
    let stroke = vec![[0.0, 0.0, 1.01], [1.0, 1.0, 1.01]];
    let plain = compute_cross_field(&mesh, &features, &FieldOptions::default()).unwrap();
    let without = cube_top_median(&mesh, &plain);
    let mut medians = Vec::new();
    for weight in [0.3, 1.0, 3.0, FieldOptions::DEFAULT_STROKE_WEIGHT, 100.0] {
        let options = FieldOptions::default().with_strokes(vec![stroke.clone()]).with_stroke_weight(weight);
        let field = compute_cross_field(&mesh, &features, &options).unwrap();
        medians.push((weight, cube_top_median(&mesh, &field)));
        for e in features.edges.iter() {
            let (f, g) = mesh.edge_faces(*e);
            for f in [f, g].into_iter().flatten() {
                assert_eq!(field.angle[f], plain.angle[f], "face {f} on a feature edge moved (weight {weight})");
            }
        }
    }
    println!("cube top diagonal: median stroke-to-cross angle {without:.2}° without the stroke; by stroke weight {medians:.2?}");
    let with = medians.iter().find(|m| m.0 == FieldOptions::DEFAULT_STROKE_WEIGHT).unwrap().1;
    assert!(with < MAX_MEDIAN_DEGREES, "with the stroke: {with:.2}°");
    assert!(without > 2.0 * MAX_MEDIAN_DEGREES, "without the stroke: {without:.2}°");
}

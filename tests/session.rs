//! `pipeline::Session` (issue 19, item 1): a re-run redoes only the stages
//! whose inputs changed (the report's timings say which ran) and its result
//! equals a fresh `remesh` with the same inputs, quad for quad and
//! coordinate for coordinate.

mod common;

use common::with_faces;
use ricciquad::mesh::{shapes, SurfaceMesh};
use ricciquad::pipeline::{remesh, RemeshResult, Session, StageTimings};

/// The cube [0,1]³, 8 × 8 squares a face: 12 feature curves, fast to remesh.
fn cube() -> SurfaceMesh {
    SurfaceMesh::new(&shapes::cube(8)).unwrap()
}

/// The edges of the line x = ½ across the cube's face z = 0 (y from 0 to
/// 1), as input vertex pairs: a feature curve from crease to crease.
fn line_across_a_face(mesh: &SurfaceMesh) -> Vec<[u32; 2]> {
    let mut line: Vec<(f64, u32)> = mesh
        .vertices()
        .filter_map(|v| {
            let p = mesh.positions()[v];
            ((p.x - 0.5).abs() < 1e-9 && p.z.abs() < 1e-9).then_some((p.y, v.0))
        })
        .collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(line.len(), 9, "the cube(8) has 9 vertices on the line");
    line.windows(2).map(|w| [w[0].1, w[1].1]).collect()
}

/// Which stages ran, by their names in the report.
fn ran(timings: &StageTimings) -> Vec<&'static str> {
    let json = serde_json::to_value(timings).unwrap();
    StageTimings::NAMES.iter().copied().filter(|name| *name != "total" && json.get(name).is_some()).collect()
}

/// Same quads, same vertex positions (bit for bit).
fn assert_same(a: &RemeshResult, b: &RemeshResult, what: &str) {
    assert_eq!(a.quad_mesh.quads.len(), b.quad_mesh.quads.len(), "{what}: quad count");
    assert_eq!(a.quad_mesh.quads, b.quad_mesh.quads, "{what}: quads");
    assert_eq!(a.quad_mesh.positions, b.quad_mesh.positions, "{what}: positions");
}

/// The stage-0 edge length a session's run kept (for a fresh run that makes the same triangles).
fn stage0_length(result: &RemeshResult) -> f64 {
    result.report.components[0].retessellation.as_ref().expect("stage 0 ran").edge_length
}

#[test]
fn a_density_only_rerun_equals_a_fresh_run_and_skips_the_field() {
    let mesh = cube();
    let mut session = Session::new(mesh.clone());
    let first = session.remesh(&with_faces(300)).unwrap();
    assert_eq!(ran(&first.report.timings_ms).len(), StageTimings::NAMES.len() - 1, "a first run runs every stage");
    let fresh_first = remesh(&mesh, &with_faces(300), &mut |_| {}).unwrap();
    assert_same(&first, &fresh_first, "first run");

    let denser = session.remesh(&with_faces(450)).unwrap();
    let stages = ran(&denser.report.timings_ms);
    for skipped in ["features", "retessellation", "cross_field", "ricci"] {
        assert!(!stages.contains(&skipped), "a density-only re-run does not run {skipped}: {stages:?}");
    }
    for again in ["param", "extraction", "report"] {
        assert!(stages.contains(&again), "a density-only re-run runs {again}: {stages:?}");
    }
    let json = serde_json::to_value(&denser.report).unwrap();
    assert!(json["timings_ms"].get("cross_field").is_none(), "the JSON report has no cross_field time");
    // Stage 0 kept the triangles of the first run (450/300 is within the
    // tolerance): a fresh run at that stage-0 length is the same run.
    assert_eq!(stage0_length(&denser), stage0_length(&first));
    let mut options = with_faces(450);
    options.retess_edge_length = Some(stage0_length(&first));
    let fresh = remesh(&mesh, &options, &mut |_| {}).unwrap();
    assert_same(&denser, &fresh, "density-only re-run");
    assert!(denser.quad_mesh.quads.len() > first.quad_mesh.quads.len());
}

#[test]
fn without_stage_0_a_density_rerun_is_a_plain_fresh_run() {
    let mesh = cube();
    let mut session = Session::new(mesh.clone());
    let mut options = with_faces(300);
    options.retessellate = false;
    session.remesh(&options).unwrap();
    options.param = options.param.with_target_faces(450);
    let denser = session.remesh(&options).unwrap();
    assert!(denser.report.timings_ms.ricci.is_none());
    assert_same(&denser, &remesh(&mesh, &options, &mut |_| {}).unwrap(), "density re-run without stage 0");
}

#[test]
fn a_feature_edit_reruns_from_the_features_and_survives_later_runs() {
    let mesh = cube();
    let line = line_across_a_face(&mesh);
    let mut session = Session::new(mesh.clone());
    let original = session.remesh(&with_faces(300)).unwrap();
    session.edit_features(&line, &[]).unwrap();
    let edited = session.remesh(&with_faces(300)).unwrap();
    assert!(edited.report.timings_ms.features.is_some(), "an edit re-runs the features");
    assert!(edited.report.timings_ms.cross_field.is_some(), "and every stage after them");
    assert_eq!(edited.report.input.feature_edges, original.report.input.feature_edges + line.len());
    let mut options = with_faces(300);
    options.features = options.features.with_user_edges(line.clone(), false);
    assert_same(&edited, &remesh(&mesh, &options, &mut |_| {}).unwrap(), "edited run");

    // The edit stays for the next runs (here a density-only one).
    let denser = session.remesh(&with_faces(400)).unwrap();
    assert!(denser.report.timings_ms.features.is_none() && denser.report.timings_ms.cross_field.is_none());
    assert_eq!(denser.report.input.feature_edges, edited.report.input.feature_edges);
    options.param = options.param.with_target_faces(400);
    options.retess_edge_length = Some(stage0_length(&edited));
    assert_same(&denser, &remesh(&mesh, &options, &mut |_| {}).unwrap(), "density re-run after the edit");
    assert_eq!(session.feature_edits().0.len(), line.len());

    // Removing the added edges (and one edge of the cube's own creases) is an edit too.
    let corner_edge = {
        let v = mesh.vertices().find(|&v| mesh.positions()[v].norm() < 1e-9).unwrap();
        let h = mesh.outgoing(v).find(|&h| {
            let p = mesh.positions()[mesh.head(h)];
            p.z.abs() < 1e-9 && p.y.abs() < 1e-9
        });
        [v.0, mesh.head(h.unwrap()).0]
    };
    session.edit_features(&[], &line).unwrap();
    session.edit_features(&[], &[corner_edge]).unwrap();
    let removed = session.remesh(&with_faces(300)).unwrap();
    assert_eq!(removed.report.input.feature_edges, original.report.input.feature_edges - 1);
    assert!(session.feature_edits().0.is_empty() && session.feature_edits().1.len() == line.len() + 1);
}

#[test]
fn clearing_the_edits_returns_the_original_result() {
    let mesh = cube();
    let mut session = Session::new(mesh.clone());
    let original = session.remesh(&with_faces(300)).unwrap();
    session.edit_features(&line_across_a_face(&mesh), &[]).unwrap();
    session.remesh(&with_faces(300)).unwrap();
    session.clear_feature_edits();
    let cleared = session.remesh(&with_faces(300)).unwrap();
    assert!(cleared.report.timings_ms.features.is_some(), "clearing is an edit: the features run again");
    assert_same(&cleared, &original, "after clearing the edits");
}

#[test]
fn a_pair_that_is_not_an_edge_is_not_an_edge() {
    let mesh = cube();
    let line = line_across_a_face(&mesh);
    let mut session = Session::new(mesh.clone());
    // Two vertices of the line two steps apart: both exist, no edge joins them.
    let apart = [line[0][0], line[1][1]];
    for (pair, bad) in [(apart, apart), ([0, 1_000_000], [0, 1_000_000]), ([3, 3], [3, 3])] {
        let error = session.edit_features(&[line[0], pair], &[]).unwrap_err();
        assert_eq!(error.code(), "not_an_edge");
        assert_eq!(error.exit_code(), 2, "an input error");
        assert!(error.to_string().contains(&format!("[{}, {}]", bad[0], bad[1])), "names the pair: {error}");
    }
    let error = session.edit_features(&[], &[apart]).unwrap_err();
    assert_eq!(error.code(), "not_an_edge");
    assert_eq!(session.feature_edits(), (vec![], vec![]), "a failed edit applies nothing");
    // The same check guards user edges given as options.
    let mut options = with_faces(300);
    options.features = options.features.with_user_edges(vec![apart], false);
    assert_eq!(remesh(&mesh, &options, &mut |_| {}).unwrap_err().code(), "not_an_edge");
}

#[test]
fn a_stroke_change_reruns_from_the_field() {
    let mesh = SurfaceMesh::new(&shapes::sphere(3)).unwrap();
    let mut session = Session::new(mesh.clone());
    let options = with_faces(300);
    let plain = session.remesh(&options).unwrap();
    // A closed great circle, tilted against the octahedron's axes.
    let n = ricciquad::mesh::Vec3::new(1.0, 1.0, 1.0).normalize();
    let u = ricciquad::mesh::Vec3::new(1.0, -1.0, 0.0).normalize();
    let v = n.cross(&u);
    let stroke: Vec<[f64; 3]> = (0..=64)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 64.0;
            let p = u * a.cos() + v * a.sin();
            [p.x, p.y, p.z]
        })
        .collect();
    session.set_strokes(vec![stroke.clone()]).unwrap();
    let stroked = session.remesh(&options).unwrap();
    let stages = ran(&stroked.report.timings_ms);
    assert!(!stages.contains(&"features") && !stages.contains(&"retessellation"), "{stages:?}");
    assert!(stages.contains(&"cross_field") && stages.contains(&"ricci"), "{stages:?}");
    let mut fresh_options = options.clone();
    fresh_options.field = fresh_options.field.with_strokes(vec![stroke]);
    assert_same(&stroked, &remesh(&mesh, &fresh_options, &mut |_| {}).unwrap(), "stroked run");
    assert_ne!(stroked.quad_mesh.positions, plain.quad_mesh.positions, "the stroke changed the quads");

    // A stroke off the surface is refused and leaves the strokes as they were.
    let error = session.set_strokes(vec![vec![[0.0, 0.0, 3.0], [0.0, 0.1, 3.0]]]).unwrap_err();
    assert_eq!(error.code(), "stroke_off_surface");
    assert_eq!(session.strokes().len(), 1);
    // No strokes again: the first field, computed afresh (the session keeps
    // only the fields its last run used), the first result.
    session.set_strokes(Vec::new()).unwrap();
    assert_same(&session.remesh(&options).unwrap(), &plain, "strokes removed");
}

#[test]
fn a_ricci_option_change_reruns_from_the_flow_and_an_edit_only_its_component() {
    let mesh = cube();
    let mut session = Session::new(mesh.clone());
    let mut options = with_faces(300);
    session.remesh(&options).unwrap();
    options.ricci = options.ricci.clone().with_tolerance(0.1 * options.ricci.tolerance);
    let tighter = session.remesh(&options).unwrap();
    let stages = ran(&tighter.report.timings_ms);
    assert!(stages.contains(&"ricci") && !stages.contains(&"cross_field"), "{stages:?}");
    assert_same(&tighter, &remesh(&mesh, &options, &mut |_| {}).unwrap(), "tighter Ricci tolerance");

    // Two cubes side by side; the line across a face of the first one (its
    // vertices keep their numbers in the concatenation).
    let one = shapes::cube(8);
    let two = shapes::concatenate(&[one.clone(), shapes::transformed(&one, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [3.0, 0.0, 0.0])]);
    let two = SurfaceMesh::new(&two).unwrap();
    let mut session = Session::new(two.clone());
    session.remesh(&with_faces(600)).unwrap();
    let line = line_across_a_face(&two);
    session.edit_features(&line, &[]).unwrap();
    let edited = session.remesh(&with_faces(600)).unwrap();
    let rerun: Vec<bool> = edited.report.components.iter().map(|c| c.timings_ms.features.is_some()).collect();
    assert_eq!(rerun.iter().filter(|&&r| r).count(), 1, "only the edited component re-runs its features: {rerun:?}");
    let mut fresh = with_faces(600);
    fresh.features = fresh.features.with_user_edges(line, false);
    assert_same(&edited, &remesh(&two, &fresh, &mut |_| {}).unwrap(), "two cubes, one edited");
}

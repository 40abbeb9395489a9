//! Acceptance of the whole pipeline (issue 6) on the meshes where it holds
//! today: `remesh` with the CLI's defaults (about as many quads as input
//! vertices), its OBJ written and read back, and every property checked on
//! the re-read polygons with this file's own edge, orientation and Euler
//! counts — nothing from the extraction's data structures.
//!
//! Two levels: `valid` (all quads, manifold, oriented, the input's genus and
//! boundary loops) holds on every shared mesh with the defaults and with
//! stage 0 turned off (the paper's method on the input's own triangles);
//! `acceptable` adds the quality bounds of the issue (minimum scaled
//! Jacobian, no flipped quads, Hausdorff distance, features kept) and holds
//! with the defaults (stage 0 on) on every shared mesh and the cube.

mod common;

use common::acceptance::{assert_acceptable, check_valid, parse_obj, quality, Polygons};
use ricciquad::mesh::{shapes, SurfaceMesh};
use ricciquad::pipeline::{remesh, RemeshOptions};

/// Remeshes with the CLI's defaults and checks the output topology on the
/// re-read OBJ; returns the re-read polygons and the run's parameterization flips.
fn valid(name: &str, mesh: &SurfaceMesh, genus: i64, loops: usize) -> (Polygons, usize) {
    valid_with(name, mesh, genus, loops, RemeshOptions::default())
}

/// [`valid`] with `options` (the quad count left to the grid sizing, as the
/// CLI leaves it without `--faces`).
fn valid_with(name: &str, mesh: &SurfaceMesh, genus: i64, loops: usize, options: RemeshOptions) -> (Polygons, usize) {
    let result = remesh(mesh, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{name}: {e}"));
    let polys = parse_obj(&result.quad_mesh.to_obj());
    check_valid(name, &polys, genus, loops);
    (polys, result.report.stages.param.checks.flipped_triangles)
}

/// The quality bounds on a valid output.
fn acceptable(name: &str, mesh: &SurfaceMesh, genus: i64, loops: usize) {
    let (polys, param_flips) = valid(name, mesh, genus, loops);
    let q = quality(&polys, mesh, &RemeshOptions::default().features);
    assert_acceptable(name, &q);
    eprintln!(
        "{name}: {} quads, min SJ {:.3}, Hausdorff {:.4}, features {:.3}, param flips {}",
        polys.faces.len(),
        q.min_scaled_jacobian,
        q.hausdorff,
        q.features,
        param_flips
    );
}

/// [`acceptable`] on a shared mesh, with the genus and boundary loops its
/// SOURCES.md documents (skipped when the shared folder is missing).
fn acceptable_shared(file: &str) {
    let &(_, _, _, genus, loops) = common::SHARED_MESHES.iter().find(|m| m.0 == file).expect("a listed shared mesh");
    if let Some(mesh) = common::load_shared(file) {
        acceptable(file, &mesh, genus, loops);
    }
}

#[test]
fn cube_remeshes_to_a_valid_quad_mesh() {
    let mesh = SurfaceMesh::new(&shapes::cube(8)).unwrap();
    acceptable("cube", &mesh, 0, 0);
}

#[test]
fn sphere_remeshes_to_a_valid_quad_mesh() {
    acceptable_shared("sphere.obj");
}

#[test]
fn torus_remeshes_to_a_valid_quad_mesh() {
    acceptable_shared("torus.off");
}

/// Far below the default density a request either gives a valid quad mesh
/// or is refused as too coarse, naming the default count (a quad per input
/// vertex), which then remeshes: never an internal error. A torus of
/// revolution at 1, 4 and 12 quads (its first field has cones that a grid
/// of a few cells cannot keep apart); and the same failure at the default
/// density would stay internal, so the count is part of the decision.
#[test]
fn a_grid_too_coarse_for_the_model_is_refused_with_the_default_count() {
    let mesh = SurfaceMesh::new(&shapes::torus(40, 16, 3.0, 1.0)).unwrap();
    let mut refused = 0;
    for faces in [1, 4, 12] {
        let options = common::with_faces(faces);
        match remesh(&mesh, &options, &mut |_| {}) {
            Ok(result) => check_valid(&format!("torus at {faces}"), &parse_obj(&result.quad_mesh.to_obj()), 1, 0),
            Err(error) => {
                assert_eq!(error.code(), "density_too_coarse", "torus at {faces}: {error}");
                assert_eq!(error.exit_code(), 2);
                let ricciquad::Error::DensityTooCoarse { requested, suggested, .. } = error else { unreachable!() };
                assert_eq!((requested, suggested), (faces, mesh.vertex_count()));
                refused += 1;
            }
        }
    }
    assert!(refused > 0, "a torus at 1 quad must be refused");
    let suggested = common::with_faces(mesh.vertex_count());
    let result = remesh(&mesh, &suggested, &mut |_| {}).unwrap_or_else(|e| panic!("torus at the suggested count: {e}"));
    check_valid("torus at the suggested count", &parse_obj(&result.quad_mesh.to_obj()), 1, 0);
}

/// A hole smaller than a quad stays a hole: sphere.obj with one triangle
/// taken out, remeshed at counts whose quads are a few times the hole's
/// size, keeps its boundary loop (genus 0, one loop). The grid crosses
/// such a hole, so no loop of quad edges runs along it; the all-quad
/// repair keeps the hole nearest the input's loop open instead of closing
/// every hole (at both counts the hole was lost before, reported as a
/// broken topology).
#[test]
fn a_hole_smaller_than_a_quad_is_kept() {
    let Some(dir) = common::shared_meshes() else { return };
    let bytes = std::fs::read(dir.join("sphere.obj")).unwrap();
    let mut sphere = ricciquad::io::read_mesh(&bytes, Some(ricciquad::io::Format::Obj)).unwrap();
    sphere.triangles.remove(0);
    let mesh = SurfaceMesh::new(&sphere).unwrap();
    for faces in [100, 200] {
        let result = remesh(&mesh, &common::with_faces(faces), &mut |_| {}).unwrap_or_else(|e| panic!("sphere with a hole at {faces}: {e}"));
        check_valid(&format!("sphere with a hole at {faces}"), &parse_obj(&result.quad_mesh.to_obj()), 0, 1);
    }
}

#[test]
fn eight_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("eight.off");
}

/// With stage 0 off (`--keep-triangulation`), every shared mesh still gives
/// an all-quad manifold with the input's genus and boundary loops (the
/// acceptable runs below cover the defaults).
#[test]
fn shared_meshes_remesh_to_valid_quad_meshes_on_their_own_triangles() {
    let mut options = RemeshOptions::default();
    options.retessellate = false;
    for &(file, _, _, genus, loops) in common::SHARED_MESHES {
        let Some(mesh) = common::load_shared(file) else { return };
        let (polys, param_flips) = valid_with(file, &mesh, genus, loops, options.clone());
        eprintln!("{file}: {} quads on its own triangles, valid, param flips {param_flips}", polys.faces.len());
    }
}

#[test]
fn rockerarm_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("rockerarm.obj");
}

#[test]
fn kitten_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("kitten.off");
}

#[test]
fn beetle_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("beetle.off");
}

#[test]
fn camelhead_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("camelhead.off");
}

#[test]
fn smooth_feature_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("smooth_feature.off");
}

/// fandisk's two creases leaving one vertex 21.6° apart: the wedge opens to
/// a quarter turn, and the cone that leaves moves off the straight crease
/// beside it (which had kept one quad at a scaled Jacobian of 0.003).
#[test]
fn fandisk_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("fandisk.off");
}

/// block.obj's box edges carry 205 cap triangles (a corner over 179°) and
/// its hole rims needles between near-duplicate vertices; both doubled the
/// creases they sit on. With the defaults the caps are flipped before the
/// features are read, the needles left to stage 0 (collapsed first they
/// fragment the creases, see `pipeline::clean_triangulation`), and block
/// meets every bound. On its own triangles (stage 0 off) the needles are
/// collapsed too, and then the rim of the hole in the face x = −8.2 is one
/// closed feature curve.
#[test]
fn block_remeshes_to_an_acceptable_quad_mesh_through_its_repairs_and_the_retessellation() {
    let Some(mesh) = common::load_shared("block.obj") else { return };
    let mut options = RemeshOptions::default();
    let result = remesh(&mesh, &options, &mut |_| {}).expect("block remeshes");
    let polys = parse_obj(&result.quad_mesh.to_obj());
    check_valid("block.obj", &polys, 3, 0);
    let q = quality(&polys, &mesh, &options.features);
    assert_acceptable("block.obj", &q);
    let component = &result.report.components[0];
    assert!(component.flipped_caps > 0 && component.collapsed_needles == 0, "caps flipped, needles left to stage 0");
    assert!(component.retessellation.is_some());

    options.retessellate = false;
    options.param = options.param.with_target_faces(mesh.vertex_count());
    let result = remesh(&mesh, &options, &mut |_| {}).expect("block remeshes");
    let component = &result.report.components[0];
    assert!(component.flipped_caps > 0 && component.collapsed_needles > 0);
    let stage = &result.stages[0];
    let on_rim = |v: &ricciquad::mesh::VertexId| {
        let p = stage.input.positions()[*v];
        (p.x + 8.2).abs() < 0.01 && (p.y.hypot(p.z) - 6.0).abs() < 0.1
    };
    let rims: Vec<_> = stage.input_features.curves.iter().filter(|c| c.vertices.iter().all(on_rim)).collect();
    assert_eq!(rims.len(), 1, "one rim curve");
    assert!(rims[0].closed && rims[0].edges.len() >= 24, "{:?}", (rims[0].closed, rims[0].edges.len()));
}

/// spot meets every bound with the defaults. On its own triangles (stage 0
/// off), without refinement passes, the smooth field's flat metric gives its
/// muzzle half the mean grid density and the first result misses bounds
/// (Hausdorff 1.17%); the curvature-aligned retry misses fewer, is reported
/// as kept, its stage reports are the ones returned, and turning it off
/// gives the smooth field's result, which is farther from the input.
#[test]
fn spot_remeshes_to_an_acceptable_quad_mesh_and_through_the_curvature_retry_on_its_own_triangles() {
    acceptable_shared("spot.obj");
    let Some(mesh) = common::load_shared("spot.obj") else { return };
    let run = |retry: Option<f64>| {
        let mut options = RemeshOptions::default();
        options.retessellate = false;
        options.param = options.param.with_target_faces(mesh.vertex_count());
        options.retry_curvature_alignment = retry;
        // What the curvature retry does alone: no refinement passes (which
        // now bring the smooth field's quads within the bounds) and no
        // density retry.
        options.refine_hausdorff = None;
        options.retry_densities = false;
        remesh(&mesh, &options, &mut |_| {}).expect("spot remeshes")
    };
    let retried = run(RemeshOptions::default().retry_curvature_alignment);
    let component = &retried.report.components[0];
    let retry = component.curvature_retry.as_ref().expect("the first result misses a bound");
    assert!(retry.kept && retry.missed_before > 0, "{retry:?}");
    assert!(retry.missed_after.is_some_and(|after| after < retry.missed_before), "the retry misses fewer bounds: {retry:?}");
    assert_eq!(retried.stages[0].field.singularities.len(), component.stages.cross_field.singularities.len());
    let smooth = run(None);
    let first = &smooth.report.components[0];
    assert!(first.curvature_retry.is_none());
    assert!(first.quad.hausdorff.relative > component.quad.hausdorff.relative, "the retry is closer");
}

// The next three meet the Hausdorff bound only after refinement passes
// (`RemeshOptions::refine_hausdorff`): bunny's tail, fertility's thin arms
// and joint's folded first map.

#[test]
fn bunny_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("bunny.off");
}

#[test]
fn fertility_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("fertility.off");
}

#[test]
fn joint_remeshes_to_an_acceptable_quad_mesh() {
    acceptable_shared("joint.off");
}

/// A refinement pass runs where the first quad mesh misses the input by
/// more than the limit, is kept only if it comes closer, and the limit 0
/// turns it off. The CG comparison, asked for, is the first pass's: a
/// kept refinement pass still reports it without solving it again.
#[test]
fn refinement_passes_bring_the_quads_closer_and_can_be_turned_off() {
    let Some(mesh) = common::load_shared("kitten.off") else { return };
    let run = |refine: Option<f64>| {
        let mut options = RemeshOptions::default();
        options.refine_hausdorff = refine;
        options.param = options.param.with_compare_cg(true);
        // Unrefined, kitten misses a bound: keep the retries out of this.
        options.retry_curvature_alignment = None;
        options.retry_densities = false;
        remesh(&mesh, &options, &mut |_| {}).expect("kitten remeshes")
    };
    let refined = run(RemeshOptions::default().refine_hausdorff);
    let passes = &refined.report.components[0].refinement;
    assert!(!passes.is_empty(), "kitten's first quad mesh misses the input by more than the limit");
    let limit = RemeshOptions::default().refine_hausdorff.unwrap();
    assert!(passes[0].hausdorff_before > limit && passes[0].refined_faces > 0, "{passes:?}");
    for pass in passes {
        assert!(pass.max_factor > 1.0 && pass.max_factor <= ricciquad::param::sizing::MAX_TOTAL_REFINEMENT);
        if pass.kept {
            assert!(pass.hausdorff_after.unwrap() < pass.hausdorff_before, "{pass:?}");
        }
    }
    let last_kept = passes.iter().rev().find(|p| p.kept).expect("a kept pass");
    let diagonal = mesh.bbox_diagonal();
    let final_distance = refined.report.quad.hausdorff.input_to_quad / diagonal;
    assert!((final_distance - last_kept.hausdorff_after.unwrap()).abs() < 1e-12);
    assert!(final_distance < passes[0].hausdorff_before);

    let unrefined = run(None);
    assert!(unrefined.report.components[0].refinement.is_empty());
    assert!((unrefined.report.quad.hausdorff.input_to_quad / diagonal - passes[0].hausdorff_before).abs() < 1e-12);
    let cg = |result: &ricciquad::pipeline::RemeshResult| result.report.components[0].stages.param.cg.clone();
    let first_pass_cg = cg(&unrefined).expect("the first pass solves the CG comparison");
    assert!(!first_pass_cg.ricci_start.residuals.is_empty() && !first_pass_cg.zero_start.residuals.is_empty());
    assert_eq!(cg(&refined).map(|c| c.milestones), Some(first_pass_cg.milestones), "the kept pass reports the first pass's comparison");
}

/// Issue 8: `remesh --repair` from the CLI on the two shared meshes that
/// need repair (beetle.off has coincident vertex pairs, block.obj slivers)
/// writes a valid quad mesh.
#[test]
fn cli_remesh_with_repair_writes_valid_quad_meshes() {
    let Some(dir) = common::shared_meshes() else { return };
    for &(file, _, _, genus, loops) in common::SHARED_MESHES.iter().filter(|m| matches!(m.0, "beetle.off" | "block.obj")) {
        let out = std::env::temp_dir().join(format!("ricciquad-repair-{}-{file}.obj", std::process::id()));
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_ricciquad"))
            .args(["remesh", dir.join(file).to_str().unwrap(), "--repair", "-o", out.to_str().unwrap()])
            .output()
            .expect("the CLI runs");
        assert!(run.status.success(), "{file}: {}", String::from_utf8_lossy(&run.stderr));
        let polys = parse_obj(&std::fs::read_to_string(&out).expect("the OBJ was written"));
        let _ = std::fs::remove_file(&out);
        check_valid(file, &polys, genus, loops);
    }
}

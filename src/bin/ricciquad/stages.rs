//! `--stages DIR`: every stage's result in open formats, so any viewer can
//! show it. OBJ for geometry (lines with `l`, points with `p`, uv with `vt`),
//! CSV for per-vertex scalars.
//!
//! | file | stage | content |
//! |---|---|---|
//! | `features.obj` | 1 | the input's vertices, feature edges as lines, corners as points |
//! | `cross_field.obj` | 2 | per face two line segments through the centroid, one per cross axis |
//! | `cones.obj` | 2–3 | the singular vertices as points |
//! | `conformal_factor.csv` | 3 | `vertex,u` with l_ij = e^{(u_i+u_j)/2}·l̄_ij |
//! | `cut.obj` | 4 | the cut graph as lines |
//! | `layout.obj` | 4 | the cut disk immersed in the plane (z = 0) |
//! | `param.obj` | 5 | the input mesh with a `vt` per face corner |
//! | `motorcycle.obj` | 6 | separatrices as polylines |
//! | `quad.obj` | 6 | the quad mesh |

use ricciquad::field::cross_directions;
use ricciquad::mesh::SurfaceMesh;
use ricciquad::param::Parameterization;
use ricciquad::pipeline::ComponentStages;
use ricciquad::Error;
use std::fmt::Write as _;

fn write(dir: &str, name: &str, text: &str) -> Result<(), Error> {
    let path = std::path::Path::new(dir).join(name);
    std::fs::write(&path, text).map_err(|e| Error::invalid_option("--stages", format!("cannot write {}: {e}", path.display())))
}

/// `v x y z` lines for every vertex of `mesh`.
fn vertex_lines(mesh: &SurfaceMesh) -> String {
    let mut text = String::new();
    for (_, x) in mesh.positions().iter() {
        let _ = writeln!(text, "v {} {} {}", x.x, x.y, x.z);
    }
    text
}

/// `cut.obj`, `layout.obj` and `param.obj` of a parameterization into `dir`
/// (created if needed).
pub fn write_param_stages(dir: &str, mesh: &SurfaceMesh, p: &Parameterization) -> Result<(), Error> {
    create_dir(dir)?;
    let mut cut = vertex_lines(mesh);
    for e in p.cut.edges() {
        let [a, b] = mesh.edge_vertices(e);
        let _ = writeln!(cut, "l {} {}", a.0 + 1, b.0 + 1);
    }
    write(dir, "cut.obj", &cut)?;

    let mut layout = String::new();
    for q in &p.layout {
        let _ = writeln!(layout, "v {} {} 0", q[0], q[1]);
    }
    for f in mesh.faces() {
        let c = mesh.face_halfedges(f).map(|h| p.cut_mesh.corner_vertex[h] + 1);
        let _ = writeln!(layout, "f {} {} {}", c[0], c[1], c[2]);
    }
    write(dir, "layout.obj", &layout)?;

    let mut param = vertex_lines(mesh);
    for h in mesh.interior_halfedges() {
        let _ = writeln!(param, "vt {} {}", p.uv[h][0], p.uv[h][1]);
    }
    for f in mesh.faces() {
        let _ = write!(param, "f");
        for h in mesh.face_halfedges(f) {
            let _ = write!(param, " {}/{}", mesh.tail(h).0 + 1, h.0 + 1);
        }
        param.push('\n');
    }
    write(dir, "param.obj", &param)
}

fn create_dir(dir: &str) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::invalid_option("--stages", format!("cannot create {dir}: {e}")))
}

/// Writes every artefact of one component into `dir` (created if needed).
pub fn write_stages(dir: &str, stages: &ComponentStages) -> Result<(), Error> {
    create_dir(dir)?;
    let mesh = &stages.mesh;
    let p = &stages.param;

    let mut features = vertex_lines(mesh);
    for &e in &stages.features.edges {
        let [a, b] = mesh.edge_vertices(e);
        let _ = writeln!(features, "l {} {}", a.0 + 1, b.0 + 1);
    }
    for &v in &stages.features.corners {
        let _ = writeln!(features, "p {}", v.0 + 1);
    }
    write(dir, "features.obj", &features)?;

    // Glyphs: two segments per face, half the mean edge length long.
    let lengths = mesh.edge_lengths();
    let half = 0.25 * lengths.as_slice().iter().sum::<f64>() / lengths.len().max(1) as f64;
    let directions = cross_directions(mesh, &stages.field);
    let normals = mesh.face_normals();
    let mut glyphs = String::new();
    let mut count = 0;
    for f in mesh.faces() {
        let c = mesh.face_vertices(f).iter().map(|&v| mesh.positions()[v]).sum::<ricciquad::mesh::Vec3>() / 3.0;
        let d = directions[f] * half;
        let d2 = normals[f].cross(&d);
        for axis in [d, d2] {
            let (a, b) = (c - axis, c + axis);
            let _ = writeln!(glyphs, "v {} {} {}\nv {} {} {}\nl {} {}", a.x, a.y, a.z, b.x, b.y, b.z, count + 1, count + 2);
            count += 2;
        }
    }
    write(dir, "cross_field.obj", &glyphs)?;

    let mut cones = vertex_lines(mesh);
    for s in &stages.field.singularities {
        let _ = writeln!(cones, "# index {}/4\np {}", s.index_quarters, s.vertex.0 + 1);
    }
    write(dir, "cones.obj", &cones)?;

    let mut u = String::from("vertex,u\n");
    for (v, value) in stages.metric.u.iter() {
        let _ = writeln!(u, "{},{}", v.0, value);
    }
    write(dir, "conformal_factor.csv", &u)?;

    write_param_stages(dir, mesh, p)?;

    let mut motorcycle = String::new();
    let mut count = 0;
    for line in &stages.motorcycle.polylines {
        for q in line {
            let _ = writeln!(motorcycle, "v {} {} {}", q[0], q[1], q[2]);
        }
        let _ = write!(motorcycle, "l");
        for i in 0..line.len() {
            let _ = write!(motorcycle, " {}", count + i + 1);
        }
        motorcycle.push('\n');
        count += line.len();
    }
    write(dir, "motorcycle.obj", &motorcycle)?;

    write(dir, "quad.obj", &stages.extraction.mesh.to_obj())
}

//! Mesh file I/O through the public API: the shared test meshes, the
//! fixtures in tests/data, every format feature on hand-written files,
//! round trips, error locations, and a no-panic mutation loop.

mod common;

use common::XorShift;
use ricciquad::io::{read_mesh, sniff_format, write_obj, write_obj_with_header, Format, ParseError};
use ricciquad::mesh::{IndexedMesh, MeshError, SurfaceMesh};
use std::collections::HashMap;
use std::path::Path;

use common::{shared_meshes, test_data as data};

/// `(file, V, F)` rows of the summary table of SOURCES.md.
fn sources_table(dir: &Path) -> Vec<(String, usize, usize)> {
    let text = std::fs::read_to_string(dir.join("SOURCES.md")).unwrap();
    text.lines()
        .filter_map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let (name, v, f) = (cells.get(1)?, cells.get(2)?, cells.get(3)?);
            if !(name.ends_with(".off") || name.ends_with(".obj")) {
                return None;
            }
            Some((name.to_string(), v.parse().ok()?, f.parse().ok()?))
        })
        .collect()
}

/// Six times the signed volume enclosed by the triangles (positive when
/// they face outward, counter-clockwise seen from outside).
fn six_volume(m: &IndexedMesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum()
}

/// How many times each directed edge is used.
fn directed_edges(m: &IndexedMesh) -> HashMap<(u32, u32), usize> {
    let mut h = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *h.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    h
}

fn assert_line(r: Result<IndexedMesh, ParseError>, line: usize) {
    let e = r.expect_err("expected a parse error");
    assert_eq!(e.line, Some(line), "{e}");
    assert_eq!(e.byte_offset, None, "{e}");
    assert_eq!(e.code(), "parse_error");
}

fn assert_offset(r: Result<IndexedMesh, ParseError>, offset: usize) {
    let e = r.expect_err("expected a parse error");
    assert_eq!(e.byte_offset, Some(offset), "{e}");
    assert_eq!(e.line, None, "{e}");
}

// ---------------------------------------------------------------- shared meshes

#[test]
fn every_shared_mesh_parses_with_the_documented_counts() {
    let Some(dir) = shared_meshes() else { return };
    let table = sources_table(&dir);
    assert!(table.len() >= 10, "SOURCES.md summary table not found");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| Format::from_path(n).is_some())
        .collect();
    files.sort();
    assert_eq!(files.len(), table.len(), "every mesh file is in the table and vice versa");
    for (name, v, f) in &table {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let format = Format::from_path(name).unwrap();
        assert_eq!(sniff_format(&bytes), Some(format), "{name}: sniffed format");
        let m = read_mesh(&bytes, None).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((m.positions.len(), m.triangles.len()), (*v, *f), "{name}: V, F");
        assert!(m.positions.iter().flatten().all(|x| x.is_finite()), "{name}");
    }
}

#[test]
fn shared_meshes_round_trip_through_obj_exactly() {
    let Some(dir) = shared_meshes() else { return };
    for (name, _, _) in sources_table(&dir) {
        let m = read_mesh(&std::fs::read(dir.join(&name)).unwrap(), None).unwrap();
        let text = write_obj(&m.positions, &m.triangles);
        let back = read_mesh(text.as_bytes(), Some(Format::Obj)).unwrap();
        assert_eq!(back, m, "{name}");
    }
}

// ---------------------------------------------------------------- fixtures

#[test]
fn cube_fixture_is_closed_and_outward() {
    let m = read_mesh(&data("cube.obj"), None).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (8, 12));
    assert!((six_volume(&m) - 6.0).abs() < 1e-12, "volume 1, outward");
    let e = directed_edges(&m);
    assert_eq!(e.len(), 36);
    assert!(e.iter().all(|(&(a, b), &n)| n == 1 && e.get(&(b, a)) == Some(&1)));
    assert!(SurfaceMesh::new(&m).is_ok());
}

#[test]
fn tetrahedron_fixture_is_closed_and_outward() {
    let m = read_mesh(&data("tetrahedron.off"), None).unwrap();
    assert_eq!((m.positions.len(), m.triangles.len()), (4, 4));
    assert!((six_volume(&m) - 1.0).abs() < 1e-12);
    assert!(SurfaceMesh::new(&m).is_ok());
}

#[test]
fn nonmanifold_fixture_has_an_edge_with_three_faces() {
    let m = read_mesh(&data("nonmanifold_fan.obj"), None).unwrap();
    let mut undirected: HashMap<(u32, u32), usize> = HashMap::new();
    for ((a, b), n) in directed_edges(&m) {
        *undirected.entry((a.min(b), a.max(b))).or_insert(0) += n;
    }
    assert_eq!(undirected.get(&(0, 1)), Some(&3));
    assert!(matches!(SurfaceMesh::new(&m), Err(MeshError::NonManifoldEdge { .. })));
}

#[test]
fn flipped_fixture_is_closed_but_inconsistent() {
    let m = read_mesh(&data("flipped_face.obj"), None).unwrap();
    let cube = read_mesh(&data("cube.obj"), None).unwrap();
    assert_eq!(m.positions, cube.positions);
    let differing: Vec<_> = m.triangles.iter().zip(&cube.triangles).filter(|(a, b)| a != b).collect();
    assert_eq!(differing.len(), 1, "exactly one face differs");
    let (a, b) = differing[0];
    assert_eq!([a[0], a[2], a[1]], *b, "and it is reversed");
    assert!(directed_edges(&m).values().any(|&n| n == 2));
    assert!(matches!(SurfaceMesh::new(&m), Err(MeshError::InconsistentOrientation { .. })));
}

#[test]
fn truncated_stl_fixture_reports_the_incomplete_facet() {
    let bytes = data("truncated.stl");
    assert_eq!(sniff_format(&bytes), Some(Format::Stl));
    assert_offset(read_mesh(&bytes, None), 84 + 50);
    assert_offset(read_mesh(&bytes, Some(Format::Stl)), 84 + 50);
}

#[test]
fn random_fixture_is_rejected_in_every_format() {
    let bytes = data("random.bin");
    assert!(read_mesh(&bytes, None).is_err());
    for f in Format::ALL {
        assert!(read_mesh(&bytes, Some(f)).is_err(), "{f}");
    }
}

// ---------------------------------------------------------------- OBJ

#[test]
fn obj_features() {
    let text = "# comment\r\no thing\r\nmtllib m.mtl\r\nv 0 0 0 1\r\nv 1 0 0 0.5 0.5 0.5\r\nv 1 1 0\r\nv 0 1 0\r\n\r\n\
                vt 0 0\r\nvt 1 0\r\nvn 0 0 1\r\ng group\r\nusemtl red\r\ns off\r\n\
                f 1/1/1 2/2/1 3/1/1 4/2/1\r\nf -4//1 -2//1 -1//1\r\nf 1/1 \\\r\n 2/2 4/1\r\nl 1 2\r\np 3\r\n";
    let m = read_mesh(text.as_bytes(), None).unwrap();
    assert_eq!(m.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3], [0, 1, 3]]);
}

#[test]
fn obj_errors_name_the_line() {
    let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    assert_line(read_mesh(format!("{head}f 1 2 0\n").as_bytes(), Some(Format::Obj)), 4);
    assert_line(read_mesh(format!("{head}# x\nf 1 2 3\nf 1 2 7\n").as_bytes(), Some(Format::Obj)), 6);
    assert_line(read_mesh(format!("{head}f -1 -2 -4\n").as_bytes(), Some(Format::Obj)), 4);
    assert_line(read_mesh(format!("{head}v 1 2 three\n").as_bytes(), Some(Format::Obj)), 4);
    assert_line(read_mesh(format!("{head}\n\nwhat is this\n").as_bytes(), Some(Format::Obj)), 6);
    assert_line(read_mesh(b"v 0 0 0\nv 1 \xe9 0\n", Some(Format::Obj)), 2);
    // Truncated mid-statement.
    assert_line(read_mesh(format!("{head}f 1 2").as_bytes(), Some(Format::Obj)), 4);
    assert_line(read_mesh(b"v 0 0 0\nv 1 0", Some(Format::Obj)), 2);
}

// ---------------------------------------------------------------- OFF

#[test]
fn off_variants() {
    let cases = [
        "OFF\n3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "COFF\n3 1 3\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n3 0 1 2\n",
        "NOFF\n3 1 3\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2 255 0 0\n",
        "STOFF\n3 1 3\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n",
        "CNOFF\n3 1 3\n0 0 0 0 0 1 9 9 9 9\n1 0 0 0 0 1 9 9 9 9\n0 1 0 0 0 1 9 9 9 9\n3 0 1 2\n",
        "# comment first\n\n  OFF  \n\n3   1\t3\n\n0 0 0\n1\n0 0\n0 1 0   # trailing\n\n3 0 1 2\n\n",
        "OFF\r\n3 1 3\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n",
    ];
    for c in cases {
        let m = read_mesh(c.as_bytes(), None).unwrap_or_else(|e| panic!("{c:?}: {e}"));
        assert_eq!(m.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], "{c:?}");
        assert_eq!(m.triangles, vec![[0, 1, 2]], "{c:?}");
    }
    let pent = read_mesh(b"OFF\n5 1 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n5 0 1 2 3 4\n", None).unwrap();
    assert_eq!(pent.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
}

#[test]
fn off_errors_name_the_line() {
    let tet = String::from_utf8(data("tetrahedron.off")).unwrap();
    // The fixture has 11 lines, faces on 8–11: cut inside the last face.
    let lines: Vec<&str> = tet.lines().collect();
    assert_eq!((lines.len(), lines[10]), (11, "3 1 2 3"));
    let cut = &tet[..tet.trim_end().len() - 2];
    assert_line(read_mesh(cut.as_bytes(), Some(Format::Off)), 11);
    // Cut after the vertices (lines 4–7): the end is reported at line 7.
    assert_line(read_mesh(lines[..7].join("\n").as_bytes(), Some(Format::Off)), 7);
    assert_line(read_mesh(format!("{}\n\n\n", lines[..7].join("\n")).as_bytes(), Some(Format::Off)), 7);
    assert_line(read_mesh(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", None), 6);
    assert_line(read_mesh(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n", None), 7);
    assert_line(read_mesh(b"OFF\n3 1 0\n0 0 0\n1 0 0.0.0\n0 1 0\n3 0 1 2\n", None), 4);
    assert_line(read_mesh(b"OFF\n3 x 0\n", None), 2);
    assert_line(read_mesh(b"OFF\n3 1 0\n0 0 0\n\xff 0 0\n", Some(Format::Off)), 4);
}

// ---------------------------------------------------------------- STL

fn cube() -> IndexedMesh {
    read_mesh(&data("cube.obj"), None).unwrap()
}

fn binary_stl(m: &IndexedMesh, header: &[u8]) -> Vec<u8> {
    let mut out = header.to_vec();
    out.resize(80, 0);
    out.extend_from_slice(&(m.triangles.len() as u32).to_le_bytes());
    for t in &m.triangles {
        out.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for x in m.positions[i as usize] {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

fn ascii_stl(m: &IndexedMesh) -> String {
    let mut s = String::from("solid cube\n");
    for t in &m.triangles {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for &i in t {
            let [x, y, z] = m.positions[i as usize];
            // Spell zeros as -0 half of the time: they must weld with 0.
            let z = if i % 2 == 0 && z == 0.0 { "-0".to_string() } else { format!("{z:e}") };
            s.push_str(&format!("      vertex {x} {y} {z}\n"));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid cube\n");
    s
}

/// Equal up to vertex renumbering: same triangles as position triples.
fn same_geometry(a: &IndexedMesh, b: &IndexedMesh) -> bool {
    let tris = |m: &IndexedMesh| {
        let mut v: Vec<[[u64; 3]; 3]> =
            m.triangles.iter().map(|t| t.map(|i| m.positions[i as usize].map(|x| (x + 0.0).to_bits()))).collect();
        v.sort();
        v
    };
    tris(a) == tris(b)
}

#[test]
fn stl_binary_and_ascii_weld_to_the_cube() {
    let c = cube();
    for bytes in
        [binary_stl(&c, b"binary cube"), binary_stl(&c, b"solid cube (but binary)"), ascii_stl(&c).into_bytes()]
    {
        assert_eq!(sniff_format(&bytes), Some(Format::Stl));
        let m = read_mesh(&bytes, None).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (8, 12));
        assert!(same_geometry(&m, &c));
        assert!(SurfaceMesh::new(&m).is_ok(), "welding restores a closed manifold");
    }
}

#[test]
fn stl_errors() {
    let bin = binary_stl(&cube(), b"cube");
    assert_offset(read_mesh(&bin[..84 + 50 * 5 + 7], Some(Format::Stl)), 84 + 50 * 5);
    assert_offset(read_mesh(&bin[..84], Some(Format::Stl)), 84);
    assert!(read_mesh(&bin[..40], Some(Format::Stl)).unwrap_err().byte_offset.is_some());
    let ascii = ascii_stl(&cube());
    // Cut after line 5 (the second vertex of the first facet).
    let cut: Vec<&str> = ascii.lines().take(5).collect();
    assert_line(read_mesh(cut.join("\n").as_bytes(), Some(Format::Stl)), 5);
    let bad = ascii.replacen("vertex 1 0", "vertex 1 zero", 1);
    let line = 1 + ascii.lines().position(|l| l.contains("vertex 1 0")).unwrap();
    assert_line(read_mesh(bad.as_bytes(), Some(Format::Stl)), line);
    assert_line(read_mesh(b"solid x\n facet normal 0 0 1\n outer lop\n", Some(Format::Stl)), 3);
}

// ---------------------------------------------------------------- PLY

/// The cube as PLY in `encoding`, with extra vertex properties (before and
/// after x/y/z, one a list), an `edge` element with a list before the faces,
/// faces as quads with a color, and a trailing `material` element.
fn cube_ply(encoding: &str) -> Vec<u8> {
    let c = cube();
    let quads: Vec<[u32; 4]> = c.triangles.chunks(2).map(|p| [p[0][0], p[0][1], p[0][2], p[1][2]]).collect();
    let mut out = format!(
        "ply\nformat {encoding} 1.0\ncomment cube with extras\nobj_info test\n\
         element vertex 8\nproperty uint8 id\nproperty float32 x\nproperty float64 y\nproperty int z\nproperty list uint8 float uv\nproperty ushort w\n\
         element edge 2\nproperty list int uint16 ends\nproperty char crease\n\
         element face 6\nproperty list ushort int vertex_indices\nproperty uchar red\n\
         element material 1\nproperty list uchar uchar name\nend_header\n"
    )
    .into_bytes();
    let big = encoding == "binary_big_endian";
    macro_rules! put {
        ($v:expr) => {{
            let v = $v;
            if encoding == "ascii" {
                out.extend(format!("{v} ").bytes());
            } else if big {
                out.extend_from_slice(&v.to_be_bytes());
            } else {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }};
    }
    let eol = |out: &mut Vec<u8>| {
        if encoding == "ascii" {
            out.push(b'\n')
        }
    };
    for (i, p) in c.positions.iter().enumerate() {
        put!(i as u8);
        put!(p[0] as f32);
        put!(p[1]);
        put!(p[2] as i32);
        put!(2u8);
        put!(0.25f32);
        put!(0.75f32);
        put!(7u16);
        eol(&mut out);
    }
    for e in [[0u16, 1], [1, 2]] {
        put!(2i32);
        put!(e[0]);
        put!(e[1]);
        put!(-1i8);
        eol(&mut out);
    }
    for q in &quads {
        put!(4u16);
        for &i in q {
            put!(i as i32);
        }
        put!(200u8);
        eol(&mut out);
    }
    put!(3u8);
    for b in *b"abc" {
        put!(b);
    }
    eol(&mut out);
    out
}

#[test]
fn ply_all_encodings_read_the_cube() {
    let c = cube();
    for enc in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let bytes = cube_ply(enc);
        assert_eq!(sniff_format(&bytes), Some(Format::Ply), "{enc}");
        let m = read_mesh(&bytes, None).unwrap_or_else(|e| panic!("{enc}: {e}"));
        assert_eq!(m, c, "{enc}: quads fan back into the cube's triangles");
    }
}

#[test]
fn ply_errors() {
    for enc in ["binary_little_endian", "binary_big_endian"] {
        let bytes = cube_ply(enc);
        let body = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        // Each vertex is 1 + 4 + 8 + 4 + (1 + 8) + 2 = 28 bytes; cut in the 3rd.
        let e = read_mesh(&bytes[..body + 2 * 28 + 10], None).unwrap_err();
        let off = e.byte_offset.expect("binary: offset");
        assert!((body + 2 * 28..=body + 2 * 28 + 10).contains(&off), "{enc}: {e}");
        // Cut in the last (material) element.
        assert!(read_mesh(&bytes[..bytes.len() - 1], None).unwrap_err().byte_offset.is_some(), "{enc}");
    }
    let ascii = String::from_utf8(cube_ply("ascii")).unwrap();
    let header_lines = ascii.lines().position(|l| l == "end_header").unwrap() + 1;
    // An out-of-range index in the first face (after 8 vertex and 2 edge lines).
    let first_face = header_lines + 8 + 2 + 1;
    let lines: Vec<String> = ascii
        .lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == first_face { l.replacen(" 0 ", " 8 ", 1) } else { l.to_string() })
        .collect();
    assert_line(read_mesh(lines.join("\n").as_bytes(), None), first_face);
    assert_line(
        read_mesh(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty flot z\n",
            None,
        ),
        6,
    );
}

// ---------------------------------------------------------------- writer

#[test]
fn write_obj_round_trips_triangles_and_quads() {
    let c = cube();
    let back = read_mesh(write_obj(&c.positions, &c.triangles).as_bytes(), None).unwrap();
    assert_eq!(back, c);
    let quads: Vec<Vec<u32>> = c.triangles.chunks(2).map(|p| vec![p[0][0], p[0][1], p[0][2], p[1][2]]).collect();
    let text = write_obj_with_header("ricciquad\nquads", &c.positions, &quads);
    assert!(text.starts_with("# ricciquad\n# quads\n"));
    assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 6);
    assert_eq!(read_mesh(text.as_bytes(), None).unwrap(), c);
    let odd = [[0.1 + 0.2, -1e-300, 6.02214076e23], [f64::MIN_POSITIVE, -0.0, 1.0 / 7.0], [1e16, 123.456, -9.99e-6]];
    let back = read_mesh(write_obj(&odd, &[[0u32, 1, 2]]).as_bytes(), Some(Format::Obj)).unwrap();
    assert_eq!(
        back.positions.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>(),
        odd.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
}

// ---------------------------------------------------------------- robustness

#[test]
fn huge_header_counts_fail_gracefully() {
    assert!(read_mesh(b"OFF\n1000000000 1000000000000 0\n0 0 0\n", None).is_err());
    let mut stl = binary_stl(&cube(), b"x");
    stl[80..84].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    assert!(read_mesh(&stl, Some(Format::Stl)).unwrap_err().byte_offset.is_some());
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
    assert!(read_mesh(ply, None).is_err());
    let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1000000000000\nproperty list uint uint vertex_indices\nend_header\n0 0 0 1 0 0 0 1 0 4000000000 0 1 2\n";
    assert!(read_mesh(ply, None).is_err());
}

#[test]
fn mutated_fixtures_never_panic() {
    let c = cube();
    let seeds: Vec<Vec<u8>> = vec![
        data("cube.obj"),
        data("tetrahedron.off"),
        data("truncated.stl"),
        binary_stl(&c, b"solid"),
        ascii_stl(&c).into_bytes(),
        cube_ply("ascii"),
        cube_ply("binary_little_endian"),
        cube_ply("binary_big_endian"),
    ];
    let mut rng = XorShift(0xDEAD_BEEF_1234_5678);
    for _ in 0..2000 {
        let mut b = seeds[rng.below(seeds.len())].clone();
        for _ in 0..1 + rng.below(3) {
            let at = rng.below(b.len() + 1);
            match rng.below(4) {
                0 if at < b.len() => b[at] = rng.next() as u8,
                1 => b.truncate(at),
                2 => b.splice(at..at, (rng.next() % 1_000_000_000).to_string().into_bytes()).for_each(drop),
                _ => {
                    let end = (at + rng.below(8)).min(b.len());
                    b.drain(at..end);
                }
            }
        }
        for f in [None, Some(Format::Obj), Some(Format::Off), Some(Format::Stl), Some(Format::Ply)] {
            if let Ok(m) = read_mesh(&b, f) {
                let n = m.positions.len();
                assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n));
            }
        }
    }
}

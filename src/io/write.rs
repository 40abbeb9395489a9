//! OBJ writer: the output format of the pipeline's meshes (triangles and quads).

use std::fmt::Write;

/// Writes vertices and polygonal faces (0-based indices, any number of
/// corners each, typically triangles `[u32; 3]` or quads `[u32; 4]`) as OBJ
/// text with 1-based `f` lines.
///
/// Coordinates are printed in the shortest form that parses back to the
/// same `f64` bit for bit, so [`read_obj`](super::read_obj) of the output
/// returns exactly `positions` (with polygons fanned into triangles). NaN and
/// infinities are written as `NaN`, `inf`, `-inf`, which the reader accepts.
///
/// Indices are not checked against `positions.len()`.
pub fn write_obj(positions: &[[f64; 3]], faces: &[impl AsRef<[u32]>]) -> String {
    write_obj_with_header("", positions, faces)
}

/// [`write_obj`] preceded by `header` as `#` comment lines (one per line of
/// `header`; nothing if it is empty), e.g. the program and options that made
/// the mesh.
pub fn write_obj_with_header(header: &str, positions: &[[f64; 3]], faces: &[impl AsRef<[u32]>]) -> String {
    // ~3 numbers of ~10 characters per vertex, ~4 indices of ~7 per face.
    let mut out = String::with_capacity(header.len() + 32 * positions.len() + 24 * faces.len());
    for line in header.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    for p in positions {
        out.push('v');
        for &x in p {
            out.push(' ');
            push_f64(&mut out, x);
        }
        out.push('\n');
    }
    for f in faces {
        out.push('f');
        for &i in f.as_ref() {
            // Writing to a String cannot fail.
            let _ = write!(out, " {}", u64::from(i) + 1);
        }
        out.push('\n');
    }
    out
}

/// Shortest round-trip decimal: plain notation for moderate magnitudes
/// (`0.125`, `-3`), exponent notation for very large or small ones, where
/// plain notation would print hundreds of zeros.
fn push_f64(out: &mut String, x: f64) {
    let a = x.abs();
    // Writing to a String cannot fail.
    let _ =
        if !x.is_finite() || a == 0.0 || (1e-5..1e16).contains(&a) { write!(out, "{x}") } else { write!(out, "{x:e}") };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::read_obj;

    #[test]
    fn triangles_and_quads() {
        let pos = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.5]];
        let quads = [[0u32, 1, 2, 3]];
        assert_eq!(write_obj(&pos, &quads), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0.5\nf 1 2 3 4\n");
        let mixed: Vec<Vec<u32>> = vec![vec![0, 1, 2], vec![0, 2, 3]];
        let s = write_obj_with_header("made by\nricciquad", &pos, &mixed);
        assert!(s.starts_with("# made by\n# ricciquad\nv 0 0 0\n"));
        assert!(s.ends_with("f 1 2 3\nf 1 3 4\n"));
    }

    #[test]
    fn floats_round_trip_bit_for_bit() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut pos = Vec::new();
        let specials = [
            0.0,
            -0.0,
            1e-300,
            -4.9e-324,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.1,
            1.0 / 3.0,
            123456789.125,
            1e-5,
            1e16,
        ];
        for (k, &s) in specials.iter().enumerate() {
            pos.push([s, -s, k as f64]);
        }
        for _ in 0..2000 {
            let mut p = [0.0; 3];
            for x in &mut p {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let v = f64::from_bits(state);
                *x = if v.is_finite() { v } else { 0.5 };
            }
            pos.push(p);
        }
        let tris = [[0u32, 1, 2]];
        let back = read_obj(write_obj(&pos, &tris).as_bytes()).unwrap();
        assert_eq!(back.positions.len(), pos.len());
        for (a, b) in pos.iter().zip(&back.positions) {
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        }
        assert_eq!(back.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn non_finite_values_are_readable() {
        let s = write_obj(&[[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]], &[[0u32, 0, 0]]);
        let back = read_obj(s.as_bytes()).unwrap();
        assert!(back.positions[0][0].is_nan());
        assert_eq!(back.positions[0][1..], [f64::INFINITY, f64::NEG_INFINITY]);
    }
}

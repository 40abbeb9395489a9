//! Wavefront OBJ reader: `v` positions and `f` faces; everything else that
//! OBJ defines (texture coordinates, normals, groups, materials, curves) is
//! skipped, and an unknown statement is an error.

use super::text::{clip, parse_f64, utf8};
use super::{Format, ParseError};
use crate::mesh::IndexedMesh;
use std::borrow::Cow;

const F: Format = Format::Obj;

/// Statements that are valid OBJ but carry nothing a triangle mesh needs.
const IGNORED: &[&str] = &[
    "vt",
    "vn",
    "vp",
    "l",
    "p",
    "o",
    "g",
    "s",
    "mg",
    "usemtl",
    "mtllib",
    "maplib",
    "usemap",
    "lod",
    "shadow_obj",
    "trace_obj",
    "bevel",
    "c_interp",
    "d_interp",
    "ctech",
    "stech",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrp",
    "sp",
    "end",
    "con",
    "call",
    "csh",
];

/// Whether `tok` starts an OBJ statement common enough to identify the format.
pub(crate) fn is_keyword(tok: &[u8]) -> bool {
    matches!(tok, b"v" | b"vt" | b"vn" | b"vp" | b"f" | b"o" | b"g" | b"s" | b"usemtl" | b"mtllib" | b"l" | b"p")
}

/// Reads an OBJ file.
///
/// - `v x y z [w | r g b]`: the first three numbers are the position.
/// - `f` (or the old `fo`) with three or more corners, each `v`, `v/vt`,
///   `v//vn` or `v/vt/vn`; indices are 1-based, negative ones count back from
///   the last vertex read. Polygons are split into a fan `(0, i, i+1)`.
/// - `#` starts a comment; a trailing `\` continues a statement on the next
///   line; CRLF and blank lines are fine.
///
/// A face may name a vertex defined later in the file; every index is checked
/// against the final vertex count.
///
/// # Errors
/// At the 1-based line of the statement: non-UTF-8 text, an unknown
/// statement, an unparsable number, a `v` with fewer than three numbers, a
/// face with fewer than three corners, an index of 0 or one naming no vertex.
pub fn read_obj(bytes: &[u8]) -> Result<IndexedMesh, ParseError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let text = utf8(bytes, F)?;
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    // The largest index that named a not-yet-read vertex, and its line.
    let mut forward: Option<(u32, usize)> = None;

    for (line_no, statement) in Statements::new(text) {
        let mut toks = statement.split_ascii_whitespace();
        let Some(keyword) = toks.next() else { continue };
        match keyword {
            "v" => {
                let mut p = [0.0; 3];
                for (k, c) in p.iter_mut().enumerate() {
                    let tok = toks.next().ok_or_else(|| {
                        ParseError::at_line(F, line_no, format!("vertex has {k} coordinates, expected 3"))
                    })?;
                    *c = parse_f64(tok).ok_or_else(|| {
                        ParseError::at_line(F, line_no, format!("bad vertex coordinate {:?}", clip(tok)))
                    })?;
                }
                positions.push(p);
            }
            "f" | "fo" => {
                corners.clear();
                for tok in toks {
                    let index = resolve_index(tok, positions.len(), line_no)?;
                    if index as usize >= positions.len() && forward.is_none_or(|(m, _)| index > m) {
                        forward = Some((index, line_no));
                    }
                    corners.push(index);
                }
                if corners.len() < 3 {
                    return Err(ParseError::at_line(
                        F,
                        line_no,
                        format!("face has {} corners, expected at least 3", corners.len()),
                    ));
                }
                fan_triangulate(&corners, &mut triangles);
            }
            k if IGNORED.contains(&k) => {}
            k => return Err(ParseError::at_line(F, line_no, format!("unknown statement {:?}", clip(k)))),
        }
    }
    if let Some((index, line)) = forward {
        if index as usize >= positions.len() {
            return Err(ParseError::at_line(
                F,
                line,
                format!("face refers to vertex {} but the file has {} vertices", u64::from(index) + 1, positions.len()),
            ));
        }
    }
    Ok(IndexedMesh { positions, triangles })
}

/// Splits a polygon `c0 c1 … cn` into the fan `(c0, ci, ci+1)`.
pub(crate) fn fan_triangulate(corners: &[u32], out: &mut Vec<[u32; 3]>) {
    if let Some((&first, rest)) = corners.split_first() {
        for w in rest.windows(2) {
            out.push([first, w[0], w[1]]);
        }
    }
}

/// The 0-based vertex of a face corner `v[/vt[/vn]]`, with `count` vertices
/// read so far (negative indices are relative to it).
fn resolve_index(tok: &str, count: usize, line: usize) -> Result<u32, ParseError> {
    let field = tok.split('/').next().unwrap_or(tok);
    let value: i64 =
        field.parse().map_err(|_| ParseError::at_line(F, line, format!("bad vertex index {:?}", clip(tok))))?;
    let index = match value {
        0 => return Err(ParseError::at_line(F, line, "vertex index 0 (OBJ indices start at 1)")),
        v if v > 0 => v - 1,
        v => {
            let resolved = i64::try_from(count).unwrap_or(i64::MAX).saturating_add(v);
            if resolved < 0 {
                return Err(ParseError::at_line(
                    F,
                    line,
                    format!("relative vertex index {v} but only {count} vertices are defined so far"),
                ));
            }
            resolved
        }
    };
    u32::try_from(index).map_err(|_| ParseError::at_line(F, line, format!("vertex index {value} is too large")))
}

/// Logical statements of an OBJ text with their 1-based starting line:
/// comments removed and `\`-continued lines joined.
struct Statements<'a> {
    rest: &'a str,
    line: usize,
}

impl<'a> Statements<'a> {
    fn new(text: &'a str) -> Self {
        Statements { rest: text, line: 0 }
    }

    /// The next physical line without its terminator and comment.
    fn physical(&mut self) -> Option<&'a str> {
        if self.rest.is_empty() {
            return None;
        }
        let (line, rest) = self.rest.split_once('\n').unwrap_or((self.rest, ""));
        self.rest = rest;
        self.line += 1;
        let line = line.split_once('#').map_or(line, |(code, _)| code);
        Some(line)
    }
}

impl<'a> Iterator for Statements<'a> {
    type Item = (usize, Cow<'a, str>);

    fn next(&mut self) -> Option<Self::Item> {
        let first = self.physical()?;
        let start = self.line;
        let Some(mut head) = continued(first) else {
            return Some((start, Cow::Borrowed(first)));
        };
        let mut joined = String::new();
        loop {
            joined.push_str(head);
            joined.push(' ');
            let Some(next) = self.physical() else { break };
            match continued(next) {
                Some(h) => head = h,
                None => {
                    joined.push_str(next);
                    break;
                }
            }
        }
        Some((start, Cow::Owned(joined)))
    }
}

/// `line` without its trailing `\` if it ends with one (before trailing whitespace).
fn continued(line: &str) -> Option<&str> {
    line.trim_end().strip_suffix('\\')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> Result<IndexedMesh, ParseError> {
        read_obj(s.as_bytes())
    }

    #[test]
    fn corner_forms_and_negative_indices() {
        let m = read(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1 1.0\nvt 0 0\nvn 0 0 1\n\
                      f 1 2 3\nf 1/1 2/1 4/1\nf 1//1 3//1 4//1\nf -3/1/1 -2/1/1 -1/1/1\n",
        )
        .unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]);
    }

    #[test]
    fn polygons_are_fanned() {
        let m = read("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0 0\nf 1 2 3 4 5\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }

    #[test]
    fn crlf_comments_continuations_and_ignored_statements() {
        let m = read("# head\r\no obj\r\ng grp\r\ns 1\r\nmtllib x.mtl\r\nusemtl m\r\n\r\nv 0 0 0 # inline\r\nv 1 \\\r\n 0 0\r\nv 0 1 0\r\nl 1 2\r\np 1\r\nf 1 2 \\\n 3\r\n")
            .unwrap();
        assert_eq!(m.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn forward_references_are_allowed() {
        let m = read("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn bad_indices_name_their_line() {
        let e = read("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 0\n").unwrap_err();
        assert_eq!(e.line, Some(5));
        let e = read("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\nf 1 2 3\n").unwrap_err();
        assert_eq!(e.line, Some(5));
        let e = read("v 0 0 0\nv 1 0 0\nf -1 -2 -3\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        let e = read("v 0 0 0\nf 1 1\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = read("v 0 0 0\nf 1 a 1\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = read("v 0 0 0\nf 1 99999999999 1\n").unwrap_err();
        assert_eq!(e.line, Some(2));
    }

    #[test]
    fn numbers_and_statements_are_checked() {
        assert_eq!(read("v 0 0\n").unwrap_err().line, Some(1));
        assert_eq!(read("v 0 0 zero\n").unwrap_err().line, Some(1));
        assert_eq!(read("v 0 0 0\nbogus 1 2\n").unwrap_err().line, Some(2));
        // Non-finite values are the mesh builder's business, not a parse error.
        let m = read("v nan inf -inf\n").unwrap();
        assert!(m.positions[0][0].is_nan() && m.positions[0][1] == f64::INFINITY);
    }
}

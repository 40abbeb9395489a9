//! Object File Format (OFF) reader, text encoding.
//!
//! Layout: an optional header keyword (`[ST][C][N][4][n]OFF`), for `nOFF` a
//! dimension, then `V F [E]`, `V` vertex records and `F` face records
//! `n i₀ … iₙ₋₁ [color]`. `#` starts a comment anywhere.

use super::obj::fan_triangulate;
use super::text::{clip, utf8, Tokens};
use super::{capped_capacity, Format, ParseError};
use crate::mesh::IndexedMesh;

const F: Format = Format::Off;

/// What an OFF header keyword announces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Header {
    /// `4OFF`: one homogeneous coordinate more per vertex.
    four: bool,
    /// `nOFF`: the dimension is given as the next token.
    ndim: bool,
}

/// Parses an OFF header keyword: optional `ST`, `C`, `N`, `4`, `n` prefixes
/// (in that order) before `OFF`. The `ST`, `C` and `N` extras need no record
/// here, since each vertex's trailing fields are skipped with its line.
fn parse_header(tok: &[u8]) -> Option<Header> {
    let mut rest = tok.strip_suffix(b"OFF")?;
    let mut h = Header::default();
    for prefix in [&b"ST"[..], b"C", b"N", b"4", b"n"] {
        if let Some(r) = rest.strip_prefix(prefix) {
            rest = r;
            match prefix {
                b"4" => h.four = true,
                b"n" => h.ndim = true,
                _ => {}
            }
        }
    }
    rest.is_empty().then_some(h)
}

/// Whether `tok` is an OFF header keyword (`OFF`, `COFF`, `NOFF`, `STOFF`, …).
pub(crate) fn is_header_keyword(tok: &[u8]) -> bool {
    parse_header(tok).is_some()
}

/// Reads an OFF file.
///
/// Header variants `OFF`, `COFF`, `NOFF`, `STOFF`, `CNOFF`, `4OFF` and
/// `nOFF` (with its dimension, at least 3) are accepted, and the header may
/// be missing altogether. Each vertex record contributes its first three
/// coordinates; whatever follows on the line of its last coordinate
/// (colors, normals, texture coordinates, a homogeneous `w`) is ignored.
/// Each face record is `n` followed by `n ≥ 3` 0-based indices, fanned into
/// `n − 2` triangles; the rest of its line (a face color) is ignored. Records
/// may wrap over several lines, but two records may not share a line.
///
/// # Errors
/// At a 1-based line: non-UTF-8 text, a malformed header or counts line, an
/// unparsable number, a face with fewer than 3 corners or an index ≥ V, the
/// file ending before the counted vertices and faces (truncation), data
/// after the last counted face, the binary encoding (`OFF BINARY`).
pub fn read_off(bytes: &[u8]) -> Result<IndexedMesh, ParseError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let text = utf8(bytes, F)?;
    let mut toks = Tokens::new(text);

    // Header keyword, if any: otherwise the first token is the vertex count.
    let (first, first_line) = toks.expect(F, "the OFF header")?;
    let mut pending_count = None;
    let mut dim = 3u64;
    match parse_header(first.as_bytes()) {
        Some(h) => {
            if h.ndim {
                let (d, line) = toks.expect_u64(F, "the dimension of nOFF")?;
                if d < 3 {
                    return Err(ParseError::at_line(F, line, format!("dimension {d} < 3")));
                }
                dim = d;
            }
            if h.four {
                dim += 1;
            }
        }
        None if first.bytes().all(|b| b.is_ascii_digit()) => pending_count = Some(first),
        None => {
            return Err(ParseError::at_line(F, first_line, format!("expected the OFF header, found {:?}", clip(first))))
        }
    }
    let header_line = first_line;

    // Counts: V F [E]; the edge count and anything else on the line is unused.
    let (nv, nv_line) = match pending_count {
        Some(tok) => {
            (tok.parse::<u64>().map_err(|_| ParseError::at_line(F, first_line, "bad vertex count"))?, first_line)
        }
        None => {
            let (tok, line) = toks.expect(F, "the vertex count")?;
            if line == header_line && tok.eq_ignore_ascii_case("BINARY") {
                return Err(ParseError::at_line(F, line, "binary OFF is not supported"));
            }
            let nv = tok.parse::<u64>().map_err(|_| {
                ParseError::at_line(F, line, format!("expected the vertex count, found {:?}", clip(tok)))
            })?;
            (nv, line)
        }
    };
    let (nf, _) = toks.expect_u64(F, "the face count")?;
    toks.skip_line();
    if nv > u64::from(u32::MAX) {
        return Err(ParseError::at_line(F, nv_line, format!("{nv} vertices exceed the 2³² limit of vertex indices")));
    }

    let remaining = text.len().saturating_sub(toks.pos());
    let mut positions = Vec::with_capacity(capped_capacity(nv, remaining, 6));
    for _ in 0..nv {
        let mut p = [0.0; 3];
        for c in &mut p {
            *c = toks.expect_f64(F, "a vertex coordinate")?;
        }
        for _ in 3..dim {
            toks.expect_f64(F, "a vertex coordinate")?;
        }
        toks.skip_line();
        positions.push(p);
    }

    let remaining = text.len().saturating_sub(toks.pos());
    let mut triangles = Vec::with_capacity(capped_capacity(nf, remaining, 8));
    let mut corners = Vec::new();
    for _ in 0..nf {
        let (n, line) = toks.expect_u64(F, "a face's corner count")?;
        if n < 3 {
            return Err(ParseError::at_line(F, line, format!("face has {n} corners, expected at least 3")));
        }
        corners.clear();
        for _ in 0..n {
            let (i, line) = toks.expect_u64(F, "a vertex index")?;
            if i >= nv {
                return Err(ParseError::at_line(
                    F,
                    line,
                    format!("vertex index {i} out of range (the file has {nv} vertices)"),
                ));
            }
            // i < nv ≤ u32::MAX, checked above.
            corners.push(i as u32);
        }
        toks.skip_line();
        fan_triangulate(&corners, &mut triangles);
    }

    if let Some((tok, line)) = toks.next_token() {
        return Err(ParseError::at_line(
            F,
            line,
            format!("unexpected {:?} after the last face (the header counts {nv} vertices and {nf} faces)", clip(tok)),
        ));
    }
    Ok(IndexedMesh { positions, triangles })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> Result<IndexedMesh, ParseError> {
        read_off(s.as_bytes())
    }

    const TET: &str = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";

    #[test]
    fn header_keywords() {
        for ok in ["OFF", "COFF", "NOFF", "CNOFF", "STOFF", "STCNOFF", "4OFF", "nOFF", "4nOFF"] {
            assert!(is_header_keyword(ok.as_bytes()), "{ok}");
        }
        for bad in ["OF", "off", "XOFF", "NCOFF", "OFFX", ""] {
            assert!(!is_header_keyword(bad.as_bytes()), "{bad}");
        }
    }

    #[test]
    fn plain_tetrahedron() {
        let m = read(TET).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]);
    }

    #[test]
    fn variants_with_extra_fields() {
        let coff = "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 1 0 0\n";
        let noff = "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n";
        let stoff = "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n";
        let four = "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n";
        let n = "nOFF 4\n3 1 0\n0 0 0 9\n1 0 0 9\n0 1 0 9\n3 0 1 2\n";
        for s in [coff, noff, stoff, four, n] {
            let m = read(s).unwrap_or_else(|e| panic!("{s}: {e}"));
            assert_eq!(m.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], "{s}");
            assert_eq!(m.triangles, vec![[0, 1, 2]], "{s}");
        }
    }

    #[test]
    fn layout_tolerance() {
        // Comments, blank lines, counts on the header line, a wrapped vertex,
        // CRLF, no edge count, a quad and a colored face.
        let s = "# c\r\n\r\nOFF 5 2\r\n0 0 0\r\n1 0\r\n 0\r\n# mid\r\n1 1 0\r\n0 1 0\r\n\t2 2 2  \r\n4 0 1 2 3\r\n3 0 1 4 0.5 0.5 0.5\r\n";
        let m = read(s).unwrap();
        assert_eq!(m.positions.len(), 5);
        assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
        // No header keyword at all.
        let m = read("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
        assert_eq!(m.triangles.len(), 1);
    }

    #[test]
    fn errors_have_lines() {
        // Truncated in the faces: the error is at the last line.
        let e = read("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1").unwrap_err();
        assert_eq!(e.line, Some(8));
        // Vertex count larger than the vertices: faces are read as vertices
        // and the file ends early.
        assert!(read("OFF\n5 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").is_err());
        // Too few faces counted: the extra face is reported.
        let e = read("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n").unwrap_err();
        assert_eq!(e.line, Some(7));
        let e = read("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").unwrap_err();
        assert_eq!(e.line, Some(6));
        let e = read("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n").unwrap_err();
        assert_eq!(e.line, Some(4));
        let e = read("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n").unwrap_err();
        assert_eq!(e.line, Some(6));
        let e = read("OFF\nthree 1 0\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        assert_eq!(read("OFF BINARY\n").unwrap_err().line, Some(1));
        assert_eq!(read("").unwrap_err().line, Some(1));
    }

    #[test]
    fn huge_counts_fail_without_allocating() {
        assert!(read("OFF\n4000000000 1000000000000 0\n0 0 0\n").is_err());
        assert!(read("OFF\n99999999999 1 0\n").is_err());
        assert!(read("OFF\n3 18446744073709551615 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").is_err());
    }
}

//! STL reader, ASCII and binary, with exact vertex welding.
//!
//! STL stores every facet with its own three corners, so a closed surface
//! comes out as a triangle soup. Corners with bit-identical coordinates are
//! welded into one vertex (`-0.0` counts as `0.0`), which restores the
//! connectivity the writer had; nearly-equal corners are left apart, since
//! merging them would need a tolerance the file does not give.

use super::obj::fan_triangulate;
use super::text::{clip, utf8, Tokens};
use super::{capped_capacity, Format, ParseError};
use crate::mesh::IndexedMesh;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

const F: Format = Format::Stl;
const HEADER: usize = 80;
const FACET: usize = 50;

/// The facet count of a binary header, if there are at least 84 bytes.
fn binary_count(bytes: &[u8]) -> Option<u32> {
    let c = bytes.get(HEADER..HEADER + 4)?;
    Some(u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

/// The byte length a binary STL with `count` facets has.
fn binary_len(count: u32) -> u64 {
    (HEADER as u64 + 4) + FACET as u64 * u64::from(count)
}

/// Whether `bytes` is a binary STL whose header count matches its length
/// exactly: the robust test, since binary headers may also begin with "solid".
pub(crate) fn is_exact_binary(bytes: &[u8]) -> bool {
    binary_count(bytes).is_some_and(|n| binary_len(n) == bytes.len() as u64)
}

/// Whether the first kilobyte is text: printable ASCII, whitespace or
/// UTF-8 continuation bytes; no NUL or other control characters.
fn is_text_prefix(bytes: &[u8]) -> bool {
    bytes.iter().take(1024).all(|&b| b >= 0x20 && b != 0x7f || matches!(b, b'\t' | b'\n' | b'\r' | 0x0c))
}

/// Whether `bytes` starts (after whitespace) with `solid` and looks like text.
pub(crate) fn looks_ascii(bytes: &[u8]) -> bool {
    let start = bytes.iter().position(|&b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    bytes.get(start..start + 5).is_some_and(|s| s.eq_ignore_ascii_case(b"solid")) && is_text_prefix(bytes)
}

/// Whether `bytes` could be a (possibly damaged) binary STL: long enough
/// for the header and not text.
pub(crate) fn looks_binary(bytes: &[u8]) -> bool {
    bytes.len() >= HEADER + 4 && !is_text_prefix(bytes)
}

/// Reads an STL file, ASCII or binary, welding bit-identical corners.
///
/// Binary is recognised by its length matching the header's facet count
/// (`84 + 50·n` bytes), whatever the header says; ASCII by a leading
/// `solid` in text. A binary file with bytes after the last facet is read,
/// the extra bytes ignored. ASCII keywords are case-insensitive, several
/// `solid … endsolid` blocks may follow each other, and an `outer loop` of
/// more than 3 vertices is fanned into triangles.
///
/// # Errors
/// Binary: a file shorter than its header's facet count, with the byte
/// offset of the first incomplete facet. ASCII: non-UTF-8 text, an
/// unexpected keyword, an unparsable number, a loop of fewer than 3 vertices
/// or a missing `endsolid`, with its line. Either: more than 2³² vertices.
pub fn read_stl(bytes: &[u8]) -> Result<IndexedMesh, ParseError> {
    if let Some(text) = bytes.strip_prefix(b"\xEF\xBB\xBF").filter(|t| looks_ascii(t)) {
        return read_ascii(text); // a UTF-8 byte order mark before "solid"
    }
    if is_exact_binary(bytes) || (!looks_ascii(bytes) && bytes.len() >= HEADER + 4) {
        read_binary(bytes)
    } else if looks_ascii(bytes) {
        read_ascii(bytes)
    } else {
        Err(ParseError::at_offset(
            F,
            bytes.len(),
            format!("{} bytes is neither ASCII STL (\"solid …\") nor binary STL (at least 84 bytes)", bytes.len()),
        ))
    }
}

/// Binary STL: 80-byte header, u32 facet count, then per facet a normal and
/// three corners as little-endian f32 and a u16 attribute.
fn read_binary(bytes: &[u8]) -> Result<IndexedMesh, ParseError> {
    let count = binary_count(bytes)
        .ok_or_else(|| ParseError::at_offset(F, bytes.len(), "file ends inside the 84-byte header"))?;
    let data = bytes.get(HEADER + 4..).unwrap_or(&[]);
    let complete = data.len() / FACET;
    if (complete as u64) < u64::from(count) {
        return Err(ParseError::at_offset(
            F,
            HEADER + 4 + complete * FACET,
            format!(
                "truncated: the header counts {count} facets but the file ends at byte {} after {complete}",
                bytes.len()
            ),
        ));
    }
    let count = count as usize; // ≤ complete, so it fits
    let mut welder = Welder::with_capacity(count.saturating_mul(3) / 2);
    let mut triangles = Vec::with_capacity(count);
    for (k, facet) in data.chunks_exact(FACET).take(count).enumerate() {
        let mut tri = [0u32; 3];
        for (c, slot) in tri.iter_mut().enumerate() {
            let mut p = [0.0f64; 3];
            for (d, x) in p.iter_mut().enumerate() {
                // Skip the 12-byte normal; corners are 12 bytes each.
                let at = 12 + 12 * c + 4 * d;
                let b = &facet[at..at + 4];
                *x = f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]));
            }
            *slot = welder
                .index(p)
                .ok_or_else(|| ParseError::at_offset(F, HEADER + 4 + k * FACET, "more than 2³² vertices"))?;
        }
        triangles.push(tri);
    }
    Ok(IndexedMesh { positions: welder.positions, triangles })
}

/// ASCII STL: `solid name`, facets of `facet normal nx ny nz / outer loop /
/// vertex x y z … / endloop / endfacet`, then `endsolid [name]`.
fn read_ascii(bytes: &[u8]) -> Result<IndexedMesh, ParseError> {
    let text = utf8(bytes, F)?;
    let mut toks = Tokens::new(text);
    // A facet takes at least ~100 bytes of text ("facet normal … endfacet").
    let mut welder = Welder::with_capacity(capped_capacity(u64::MAX, text.len(), 100));
    let mut triangles = Vec::with_capacity(capped_capacity(u64::MAX, text.len(), 100));
    let mut corners = Vec::new();
    let mut in_solid = false;
    let mut solids = 0usize;
    loop {
        let Some((tok, line)) = toks.next_token() else {
            if in_solid {
                return Err(ParseError::at_line(F, toks.line(), "unexpected end of file, expected endsolid"));
            }
            if solids == 0 {
                return Err(ParseError::at_line(F, toks.line(), "empty file, expected solid"));
            }
            break;
        };
        let unexpected = |want: &str| ParseError::at_line(F, line, format!("expected {want}, found {:?}", clip(tok)));
        if !in_solid {
            if !tok.eq_ignore_ascii_case("solid") {
                return Err(unexpected("solid"));
            }
            toks.skip_line(); // the solid's name
            in_solid = true;
            solids += 1;
            continue;
        }
        if tok.eq_ignore_ascii_case("endsolid") {
            toks.skip_line();
            in_solid = false;
            continue;
        }
        if !tok.eq_ignore_ascii_case("facet") {
            return Err(unexpected("facet or endsolid"));
        }
        keyword(&mut toks, "normal")?;
        for _ in 0..3 {
            toks.expect_f64(F, "a normal component")?;
        }
        keyword(&mut toks, "outer")?;
        keyword(&mut toks, "loop")?;
        corners.clear();
        let loop_line = toks.line();
        loop {
            let (tok, line) = toks.expect(F, "vertex or endloop")?;
            if tok.eq_ignore_ascii_case("endloop") {
                break;
            }
            if !tok.eq_ignore_ascii_case("vertex") {
                return Err(ParseError::at_line(F, line, format!("expected vertex or endloop, found {:?}", clip(tok))));
            }
            let mut p = [0.0; 3];
            for x in &mut p {
                *x = toks.expect_f64(F, "a vertex coordinate")?;
            }
            let i = welder.index(p).ok_or_else(|| ParseError::at_line(F, line, "more than 2³² vertices"))?;
            corners.push(i);
        }
        if corners.len() < 3 {
            return Err(ParseError::at_line(
                F,
                loop_line,
                format!("loop has {} vertices, expected at least 3", corners.len()),
            ));
        }
        keyword(&mut toks, "endfacet")?;
        fan_triangulate(&corners, &mut triangles);
    }
    Ok(IndexedMesh { positions: welder.positions, triangles })
}

/// Consumes the keyword `want` (case-insensitive) or fails at its line.
fn keyword(toks: &mut Tokens<'_>, want: &str) -> Result<(), ParseError> {
    let (tok, line) = toks.expect(F, want)?;
    if tok.eq_ignore_ascii_case(want) {
        Ok(())
    } else {
        Err(ParseError::at_line(F, line, format!("expected {want}, found {:?}", clip(tok))))
    }
}

/// Assigns one index per distinct position, by the bit pattern of its
/// coordinates (with `-0.0` mapped to `0.0`, so the two zeros weld).
struct Welder {
    map: HashMap<[u64; 3], u32, BuildHasherDefault<CoordHasher>>,
    positions: Vec<[f64; 3]>,
}

impl Welder {
    fn with_capacity(n: usize) -> Self {
        Welder { map: HashMap::with_capacity_and_hasher(n, Default::default()), positions: Vec::with_capacity(n) }
    }

    /// The index of `p`, new if it was not seen; `None` past `u32::MAX` vertices.
    fn index(&mut self, p: [f64; 3]) -> Option<u32> {
        // x + 0.0 turns -0.0 into +0.0 and leaves every other value as is.
        let key = p.map(|x| (x + 0.0).to_bits());
        if let Some(&i) = self.map.get(&key) {
            return Some(i);
        }
        let i = u32::try_from(self.positions.len()).ok()?;
        self.map.insert(key, i);
        self.positions.push(p);
        Some(i)
    }
}

/// A fast multiplicative hasher for coordinate bit patterns (the default
/// SipHash is several times slower and its DoS resistance buys nothing for
/// a file the user loads themselves).
#[derive(Default)]
struct CoordHasher(u64);

impl Hasher for CoordHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(26) ^ x).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A binary STL of `tris` (as f32 corners), with an optional header text.
    pub(crate) fn binary_stl(header: &[u8], tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut out = header.to_vec();
        out.resize(HEADER, b' ');
        out.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            out.extend_from_slice(&[0u8; 12]);
            for c in t {
                for x in c {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
            out.extend_from_slice(&0u16.to_le_bytes());
        }
        out
    }

    /// Two triangles of a unit square, sharing the diagonal, with a -0.0.
    pub(crate) fn square() -> Vec<[[f32; 3]; 3]> {
        vec![[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]], [[-0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]]
    }

    #[test]
    fn binary_welds_and_ignores_solid_header() {
        let bytes = binary_stl(b"solid pretending to be ascii", &square());
        let m = read_stl(&bytes).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn binary_truncation_reports_the_incomplete_facet() {
        let bytes = binary_stl(b"x", &square());
        let cut = &bytes[..84 + 50 + 20];
        let e = read_stl(cut).unwrap_err();
        assert_eq!(e.byte_offset, Some(84 + 50));
        // Even with a "solid" header, a truncated binary is read as binary.
        let bytes = binary_stl(b"solid x", &square());
        let e = read_stl(&bytes[..100]).unwrap_err();
        assert_eq!(e.byte_offset, Some(84));
        assert!(read_stl(&bytes[..50]).is_err());
    }

    #[test]
    fn huge_binary_count_fails_fast() {
        let mut bytes = binary_stl(b"", &square());
        bytes[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        assert_eq!(read_stl(&bytes).unwrap_err().byte_offset, Some(84 + 100));
    }

    #[test]
    fn ascii_welds_and_fans() {
        let s = "solid sq\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n\
                 FACET NORMAL 0 0 1\n OUTER LOOP\n VERTEX -0 0 0\n VERTEX 1 1 0\n VERTEX 0 1 0\n VERTEX -1 1 0\n ENDLOOP\n ENDFACET\nendsolid sq\n\
                 solid second\nendsolid\n";
        let m = read_stl(s.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 5);
        let with_bom = [&b"\xEF\xBB\xBF"[..], s.as_bytes()].concat();
        assert_eq!(read_stl(&with_bom).unwrap(), m);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }

    #[test]
    fn ascii_errors_have_lines() {
        let e = read_stl(
            b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n",
        )
        .unwrap_err();
        assert_eq!(e.line, Some(3));
        let e = read_stl(b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 q 0\n").unwrap_err();
        assert_eq!(e.line, Some(5));
        let e = read_stl(b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n").unwrap_err();
        assert_eq!(e.line, Some(4));
        let e = read_stl(
            b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n",
        )
        .unwrap_err();
        assert!(e.message.contains("endsolid"));
        let e = read_stl(b"solid a\nbanana\n").unwrap_err();
        assert_eq!(e.line, Some(2));
    }
}

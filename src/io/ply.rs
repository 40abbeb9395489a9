//! PLY (Stanford polygon file) reader: ascii, binary_little_endian and
//! binary_big_endian, version 1.0.
//!
//! The header declares elements in file order, each with a count and typed
//! properties; the body holds the instances. We keep `x`, `y`, `z` of
//! `vertex` and the `vertex_indices` (or `vertex_index`) list of `face`, and
//! step over every other property and element, which in binary needs the
//! size of each one, list lengths included.

use super::obj::fan_triangulate;
use super::text::{clip, line_of, parse_f64, Tokens};
use super::{capped_capacity, Format, ParseError};
use crate::mesh::IndexedMesh;

const F: Format = Format::Ply;

/// Whether `bytes` begins with the PLY magic line.
pub(crate) fn has_magic(bytes: &[u8]) -> bool {
    bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n")
}

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Scalar(Scalar),
    /// A list: the type of its length, then of its items.
    List(Scalar, Scalar),
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
    /// Header line declaring it, for errors about the declaration.
    line: usize,
}

impl Element {
    /// Bytes per instance in binary if no property is a list.
    fn fixed_size(&self) -> Option<usize> {
        self.props.iter().try_fold(0usize, |acc, p| match p.kind {
            Kind::Scalar(s) => Some(acc + s.size()),
            Kind::List(..) => None,
        })
    }

    /// A lower bound on the bytes per instance, binary or text.
    fn min_size(&self) -> usize {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) | Kind::List(s, _) => s.size(),
            })
            .sum::<usize>()
            .max(1)
    }

    fn find(&self, name: &str) -> Option<usize> {
        self.props.iter().position(|p| p.name == name)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset where the body starts.
    body: usize,
    /// 1-based line where the body starts (for ascii).
    body_line: usize,
}

fn header_error(line: usize, message: impl Into<String>) -> ParseError {
    ParseError::at_line(F, line, message)
}

/// Parses the header up to and including the `end_header` line.
fn parse_header(bytes: &[u8]) -> Result<Header, ParseError> {
    if !has_magic(bytes) {
        return Err(header_error(1, "missing the \"ply\" magic line"));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut pos = 0usize;
    let mut line_no = 0usize;
    loop {
        let rest = bytes.get(pos..).unwrap_or(&[]);
        let Some(nl) = rest.iter().position(|&b| b == b'\n') else {
            return Err(header_error(line_no.max(1), "the header ends without end_header"));
        };
        line_no += 1;
        let raw = &rest[..nl];
        pos += nl + 1;
        let line = std::str::from_utf8(raw).map_err(|_| header_error(line_no, "header line is not UTF-8 text"))?;
        let mut words = line.split_ascii_whitespace();
        let Some(keyword) = words.next() else { continue };
        match keyword {
            "ply" if line_no == 1 => {}
            "comment" | "obj_info" => {}
            "format" => {
                let enc = match words.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    other => {
                        return Err(header_error(line_no, format!("unknown format {:?}", clip(other.unwrap_or("")))))
                    }
                };
                match words.next() {
                    Some("1.0" | "1") => {}
                    other => {
                        return Err(header_error(
                            line_no,
                            format!("unsupported version {:?} (expected 1.0)", clip(other.unwrap_or(""))),
                        ))
                    }
                }
                encoding = Some(enc);
            }
            "element" => {
                let (Some(name), Some(count)) = (words.next(), words.next()) else {
                    return Err(header_error(line_no, "expected element <name> <count>"));
                };
                let count = count
                    .parse::<u64>()
                    .map_err(|_| header_error(line_no, format!("bad element count {:?}", clip(count))))?;
                elements.push(Element { name: name.to_string(), count, props: Vec::new(), line: line_no });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(header_error(line_no, "property before any element"));
                };
                let scalar = |name: Option<&str>| {
                    name.and_then(Scalar::from_name).ok_or_else(|| {
                        header_error(line_no, format!("unknown property type {:?}", clip(name.unwrap_or(""))))
                    })
                };
                let first = words.next();
                let kind = if first == Some("list") {
                    let count = scalar(words.next())?;
                    let item = scalar(words.next())?;
                    if !count.is_integer() {
                        return Err(header_error(line_no, "list length type must be an integer type"));
                    }
                    Kind::List(count, item)
                } else {
                    Kind::Scalar(scalar(first)?)
                };
                let name = words.next().ok_or_else(|| header_error(line_no, "property without a name"))?;
                element.props.push(Property { name: name.to_string(), kind });
            }
            "end_header" => break,
            other => return Err(header_error(line_no, format!("unknown header keyword {:?}", clip(other)))),
        }
    }
    let encoding = encoding.ok_or_else(|| header_error(line_no, "the header has no format line"))?;
    Ok(Header { encoding, elements, body: pos, body_line: line_no + 1 })
}

/// Where the body is read from, with error locations in its own terms.
enum Body<'a> {
    Ascii(Tokens<'a>),
    Binary { data: &'a [u8], pos: usize, big: bool },
}

impl<'a> Body<'a> {
    /// The next value as a float (any type).
    fn float(&mut self, ty: Scalar) -> Result<f64, ParseError> {
        match self {
            Body::Ascii(toks) => {
                let (tok, line) = toks.expect(F, "a property value")?;
                parse_f64(tok).ok_or_else(|| ParseError::at_line(F, line, format!("bad number {:?}", clip(tok))))
            }
            Body::Binary { .. } => {
                let (raw, _) = self.binary(ty)?;
                Ok(raw.as_f64())
            }
        }
    }

    /// The next value of an integer type, with where it was found.
    fn int(&mut self, ty: Scalar) -> Result<(i64, Where), ParseError> {
        match self {
            Body::Ascii(toks) => {
                let (tok, line) = toks.expect(F, "an integer")?;
                let v = tok.parse::<i64>().ok().or_else(|| {
                    // Some writers print integers as "3.0".
                    parse_f64(tok).filter(|x| x.fract() == 0.0 && x.abs() < 9.0e15).map(|x| x as i64)
                });
                v.map(|v| (v, Where::Line(line)))
                    .ok_or_else(|| ParseError::at_line(F, line, format!("expected an integer, found {:?}", clip(tok))))
            }
            Body::Binary { .. } => {
                let (raw, at) = self.binary(ty)?;
                Ok((raw.as_i64(), Where::Offset(at)))
            }
        }
    }

    /// Steps over one value.
    fn skip(&mut self, ty: Scalar) -> Result<(), ParseError> {
        match self {
            Body::Ascii(toks) => toks.expect(F, "a property value").map(|_| ()),
            Body::Binary { .. } => self.skip_bytes(ty.size(), 1),
        }
    }

    /// Steps over `n` binary values of `size` bytes (no-op for ascii callers).
    fn skip_bytes(&mut self, size: usize, n: u64) -> Result<(), ParseError> {
        if let Body::Binary { data, pos, .. } = self {
            let total = usize::try_from(n).ok().and_then(|n| n.checked_mul(size));
            match total.and_then(|t| pos.checked_add(t)).filter(|&end| end <= data.len()) {
                Some(end) => *pos = end,
                None => return Err(ParseError::at_offset(F, *pos, "unexpected end of file")),
            }
        }
        Ok(())
    }

    fn binary(&mut self, ty: Scalar) -> Result<(Raw, usize), ParseError> {
        let Body::Binary { data, pos, big } = self else {
            return Err(ParseError::at_offset(F, 0, "internal: binary read on ascii body"));
        };
        let at = *pos;
        let b = data.get(at..at + ty.size()).ok_or_else(|| ParseError::at_offset(F, at, "unexpected end of file"))?;
        *pos += ty.size();
        let big = *big;
        let mut a8 = [0u8; 8];
        a8[..b.len()].copy_from_slice(b);
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&a8[..$n]);
                if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }};
        }
        let raw = match ty {
            Scalar::I8 => Raw::Int(i64::from(num!(i8, 1))),
            Scalar::U8 => Raw::Int(i64::from(num!(u8, 1))),
            Scalar::I16 => Raw::Int(i64::from(num!(i16, 2))),
            Scalar::U16 => Raw::Int(i64::from(num!(u16, 2))),
            Scalar::I32 => Raw::Int(i64::from(num!(i32, 4))),
            Scalar::U32 => Raw::Int(i64::from(num!(u32, 4))),
            Scalar::F32 => Raw::Float(f64::from(num!(f32, 4))),
            Scalar::F64 => Raw::Float(num!(f64, 8)),
        };
        Ok((raw, at))
    }

    fn remaining(&self) -> usize {
        match self {
            Body::Ascii(t) => t.remaining(),
            Body::Binary { data, pos, .. } => data.len().saturating_sub(*pos),
        }
    }
}

#[derive(Clone, Copy)]
enum Raw {
    Int(i64),
    Float(f64),
}

impl Raw {
    fn as_f64(self) -> f64 {
        match self {
            Raw::Int(i) => i as f64,
            Raw::Float(x) => x,
        }
    }
    fn as_i64(self) -> i64 {
        match self {
            Raw::Int(i) => i,
            // Only integer types are read as integers (checked in the header
            // for list lengths and face indices); a float here saturates.
            Raw::Float(x) => x as i64,
        }
    }
}

/// A place in the file: a line of ascii, a byte of binary.
#[derive(Clone, Copy, Debug)]
enum Where {
    Line(usize),
    Offset(usize),
}

impl Where {
    fn error(self, message: impl Into<String>) -> ParseError {
        match self {
            Where::Line(l) => ParseError::at_line(F, l, message),
            Where::Offset(o) => ParseError::at_offset(F, o, message),
        }
    }
}

/// Reads a PLY file (ascii, binary_little_endian or binary_big_endian 1.0).
///
/// `vertex` elements give positions from their `x`, `y`, `z` properties
/// (any scalar type, in any order among other properties). `face` elements
/// give polygons from a `vertex_indices` or `vertex_index` list (any integer
/// length and index types), fanned into triangles. Other elements, such as
/// `edge` or `material`, and other properties are skipped; so are bytes
/// after the last element. A file with no `face` element yields no triangles.
///
/// # Errors
/// A malformed header (with its line); a `vertex` element without `x`, `y`,
/// `z` scalars, a `face` element without an integer index list, more than
/// 2³² vertices; in the body, an unparsable or missing value, a face with
/// fewer than 3 corners or an index naming no vertex, with the line (ascii)
/// or byte offset (binary) where it was read. Non-UTF-8 ascii is an error.
pub fn read_ply(bytes: &[u8]) -> Result<IndexedMesh, ParseError> {
    let header = parse_header(bytes)?;
    let mut body = match header.encoding {
        Encoding::Ascii => {
            let text = std::str::from_utf8(bytes).map_err(|e| {
                let at = e.valid_up_to();
                ParseError::at_line(F, line_of(bytes, at), format!("invalid UTF-8 at byte {at}"))
            })?;
            Body::Ascii(Tokens::starting_at(text, header.body, header.body_line))
        }
        Encoding::Little | Encoding::Big => {
            Body::Binary { data: bytes, pos: header.body, big: header.encoding == Encoding::Big }
        }
    };

    let vertex_count = header.elements.iter().filter(|e| e.name == "vertex").map(|e| e.count).sum::<u64>();
    if vertex_count > u64::from(u32::MAX) {
        let line = header.elements.iter().find(|e| e.name == "vertex").map_or(1, |e| e.line);
        return Err(header_error(line, format!("{vertex_count} vertices exceed the 2³² limit of vertex indices")));
    }

    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for element in &header.elements {
        match element.name.as_str() {
            "vertex" => read_vertices(element, &mut body, &mut positions)?,
            "face" => read_faces(element, &mut body, vertex_count, &mut triangles)?,
            _ => skip_element(element, &mut body)?,
        }
    }
    Ok(IndexedMesh { positions, triangles })
}

fn read_vertices(element: &Element, body: &mut Body<'_>, out: &mut Vec<[f64; 3]>) -> Result<(), ParseError> {
    let mut xyz = [0usize; 3];
    for (slot, name) in xyz.iter_mut().zip(["x", "y", "z"]) {
        *slot = match element.find(name).map(|i| (i, element.props[i].kind)) {
            Some((i, Kind::Scalar(_))) => i,
            Some(_) => return Err(header_error(element.line, format!("vertex property {name} is a list"))),
            None => return Err(header_error(element.line, format!("vertex element has no {name} property"))),
        };
    }
    out.reserve(capped_capacity(element.count, body.remaining(), element.min_size()));
    for _ in 0..element.count {
        let mut p = [0.0; 3];
        for (i, prop) in element.props.iter().enumerate() {
            match prop.kind {
                Kind::Scalar(s) => match xyz.iter().position(|&k| k == i) {
                    Some(axis) => p[axis] = body.float(s)?,
                    None => body.skip(s)?,
                },
                Kind::List(c, item) => skip_list(body, c, item)?,
            }
        }
        out.push(p);
    }
    Ok(())
}

fn read_faces(
    element: &Element,
    body: &mut Body<'_>,
    vertex_count: u64,
    out: &mut Vec<[u32; 3]>,
) -> Result<(), ParseError> {
    let list = element.find("vertex_indices").or_else(|| element.find("vertex_index"));
    let Some(list) = list else {
        return Err(header_error(element.line, "face element has no vertex_indices list"));
    };
    match element.props[list].kind {
        Kind::List(_, item) if item.is_integer() => {}
        _ => return Err(header_error(element.line, "vertex_indices must be a list of an integer type")),
    }
    out.reserve(capped_capacity(element.count, body.remaining(), element.min_size()));
    let mut corners = Vec::new();
    for _ in 0..element.count {
        for (i, prop) in element.props.iter().enumerate() {
            match prop.kind {
                Kind::List(c, item) if i == list => {
                    let (n, at) = body.int(c)?;
                    if n < 3 {
                        return Err(at.error(format!("face has {n} corners, expected at least 3")));
                    }
                    corners.clear();
                    for _ in 0..n {
                        let (v, at) = body.int(item)?;
                        if v < 0 || v as u64 >= vertex_count {
                            return Err(at.error(format!(
                                "vertex index {v} out of range (the file has {vertex_count} vertices)"
                            )));
                        }
                        // 0 ≤ v < vertex_count ≤ u32::MAX, checked above.
                        corners.push(v as u32);
                    }
                    fan_triangulate(&corners, out);
                }
                Kind::List(c, item) => skip_list(body, c, item)?,
                Kind::Scalar(s) => body.skip(s)?,
            }
        }
    }
    Ok(())
}

fn skip_list(body: &mut Body<'_>, count: Scalar, item: Scalar) -> Result<(), ParseError> {
    let (n, at) = body.int(count)?;
    let n = u64::try_from(n).map_err(|_| at.error(format!("negative list length {n}")))?;
    match body {
        Body::Binary { .. } => body.skip_bytes(item.size(), n),
        Body::Ascii(_) => {
            for _ in 0..n {
                body.skip(item)?;
            }
            Ok(())
        }
    }
}

fn skip_element(element: &Element, body: &mut Body<'_>) -> Result<(), ParseError> {
    if element.props.is_empty() {
        return Ok(()); // zero bytes per instance, whatever the count
    }
    if let (Body::Binary { .. }, Some(size)) = (&*body, element.fixed_size()) {
        return body.skip_bytes(size, element.count).map_err(|e| ParseError {
            message: format!("unexpected end of file in element {:?}", clip(&element.name)),
            ..e
        });
    }
    for _ in 0..element.count {
        for prop in &element.props {
            match prop.kind {
                Kind::Scalar(s) => body.skip(s)?,
                Kind::List(c, item) => skip_list(body, c, item)?,
            }
        }
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A PLY of two triangles (a quad split and one triangle) with extra
    /// vertex and face properties and an extra `edge` element before the
    /// faces, in `encoding` ("ascii", "binary_little_endian" or "binary_big_endian").
    pub(crate) fn sample(encoding: &str) -> Vec<u8> {
        let mut out = format!(
            "ply\nformat {encoding} 1.0\ncomment made by hand\nobj_info nothing\n\
             element vertex 5\nproperty float32 confidence\nproperty double x\nproperty float y\nproperty int16 z\nproperty list uchar int tags\n\
             element edge 2\nproperty int vertex1\nproperty int vertex2\nproperty list ushort uchar flags\n\
             element face 2\nproperty uchar red\nproperty list uint8 uint32 vertex_indices\nproperty float quality\n\
             end_header\n"
        )
        .into_bytes();
        let verts: [[f64; 3]; 5] =
            [[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [1.5, 2.0, 0.0], [0.0, 2.0, -3.0], [0.25, 0.5, 7.0]];
        let faces: [&[u32]; 2] = [&[0, 1, 2, 3], &[0, 1, 4]];
        let big = encoding == "binary_big_endian";
        macro_rules! put {
            ($v:expr) => {
                if big {
                    out.extend_from_slice(&$v.to_be_bytes())
                } else {
                    out.extend_from_slice(&$v.to_le_bytes())
                }
            };
        }
        if encoding == "ascii" {
            for (i, v) in verts.iter().enumerate() {
                out.extend(format!("0.5 {} {} {} {} {}\n", v[0], v[1], v[2], i % 2, "7 ".repeat(i % 2)).bytes());
            }
            out.extend(b"0 1 2 9 9\n1 2 0\n");
            for f in faces {
                let idx: Vec<String> = f.iter().map(|i| i.to_string()).collect();
                out.extend(format!("255 {} {} 0.5\n", f.len(), idx.join(" ")).bytes());
            }
        } else {
            for (i, v) in verts.iter().enumerate() {
                put!(0.5f32);
                put!(v[0]);
                put!(v[1] as f32);
                put!(v[2] as i16);
                let n = (i % 2) as u8;
                out.push(n);
                for _ in 0..n {
                    put!(7i32);
                }
            }
            for (a, b, n) in [(0i32, 1i32, 2u16), (1, 2, 0)] {
                put!(a);
                put!(b);
                put!(n);
                out.extend(std::iter::repeat_n(9u8, n as usize));
            }
            for f in faces {
                out.push(255);
                out.push(f.len() as u8);
                for &i in f {
                    put!(i);
                }
                put!(0.5f32);
            }
        }
        out
    }

    fn expected() -> IndexedMesh {
        IndexedMesh {
            positions: vec![[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [1.5, 2.0, 0.0], [0.0, 2.0, -3.0], [0.25, 0.5, 7.0]],
            triangles: vec![[0, 1, 2], [0, 2, 3], [0, 1, 4]],
        }
    }

    #[test]
    fn all_three_encodings_agree() {
        for enc in ["ascii", "binary_little_endian", "binary_big_endian"] {
            let m = read_ply(&sample(enc)).unwrap_or_else(|e| panic!("{enc}: {e}"));
            assert_eq!(m, expected(), "{enc}");
        }
    }

    #[test]
    fn crlf_header_and_vertex_index_name() {
        let s = "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty uchar x\r\nproperty char y\r\nproperty uint z\r\n\
                 element face 1\r\nproperty list int short vertex_index\r\nend_header\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 2 1 0\r\n";
        let m = read_ply(s.as_bytes()).unwrap();
        assert_eq!(m.triangles, vec![[2, 1, 0]]);
        assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
    }

    #[test]
    fn binary_truncation_has_offset() {
        let bytes = sample("binary_little_endian");
        let header_len = bytes.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        for cut in [header_len, header_len + 3, bytes.len() - 1] {
            let e = read_ply(&bytes[..cut]).unwrap_err();
            let off = e.byte_offset.expect("binary errors carry an offset");
            assert!(off >= header_len && off < cut.max(header_len + 1), "cut {cut}: offset {off}");
        }
    }

    #[test]
    fn ascii_errors_have_lines() {
        let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
        let e = read_ply(format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(13));
        let e = read_ply(format!("{head}0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n").as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(11));
        let e = read_ply(format!("{head}0 0 0\n1 0 0\n0 1 0\n2 0 1\n").as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(13));
        let e = read_ply(format!("{head}0 0 0\n1 0 0\n").as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(11));
        let e = read_ply(format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n").as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(13));
    }

    #[test]
    fn header_errors_have_lines() {
        let e = read_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n").unwrap_err();
        assert_eq!(e.line, Some(4));
        let e = read_ply(b"ply\nformat ascii 2.0\nend_header\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = read_ply(b"ply\nproperty float x\n").unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = read_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n").unwrap_err();
        assert!(e.message.contains("end_header"));
        let e = read_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        let e = read_ply(b"ply\nelement vertex 1\nend_header\n").unwrap_err();
        assert!(e.message.contains("format"));
    }

    #[test]
    fn huge_counts_fail_gracefully() {
        let e = read_ply(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0").unwrap_err();
        assert!(e.byte_offset.is_some());
        let e = read_ply(
            b"ply\nformat binary_little_endian 1.0\nelement junk 18446744073709551615\nproperty double a\nend_header\n",
        )
        .unwrap_err();
        assert!(e.byte_offset.is_some());
        // An element with no properties takes no bytes, whatever its count.
        let m = read_ply(b"ply\nformat ascii 1.0\nelement nothing 18446744073709551615\nend_header\n").unwrap();
        assert!(m.positions.is_empty());
        let e = read_ply(b"ply\nformat binary_big_endian 1.0\nelement vertex 5000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n").unwrap_err();
        assert_eq!(e.line, Some(3));
    }
}

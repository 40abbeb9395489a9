//! Mesh file readers and writers: the first stage of the pipeline, turning
//! file bytes into an unchecked [`IndexedMesh`].
//!
//! | format | encodings | notes |
//! |---|---|---|
//! | OBJ | text | `v`, `f` in every `v/vt/vn` form, negative indices, polygons fanned |
//! | OFF | text | `OFF`, `COFF`, `NOFF`, `STOFF`, `4OFF`, `nOFF` headers; polygons fanned |
//! | STL | ASCII and binary | coincident corners welded into shared vertices |
//! | PLY | ascii, binary little and big endian 1.0 | `vertex` x/y/z, `face` `vertex_indices`; other elements skipped |
//!
//! Readers check the *file*, not the *mesh*: indices must name an existing
//! vertex and numbers must parse, but NaN coordinates, degenerate or
//! non-manifold faces are left for [`SurfaceMesh::new`](crate::mesh::SurfaceMesh::new)
//! to reject with a typed [`MeshError`](crate::mesh::MeshError).
//!
//! Every reader accepts any byte sequence without panicking. Errors carry the
//! 1-based line (text) or byte offset (binary) where reading stopped. Counts
//! in headers are never trusted for allocation: capacities are capped by
//! what the remaining bytes could hold, so a header claiming 10¹² vertices
//! fails when the data runs out instead of exhausting memory.
//!
//! ```
//! use ricciquad::io::{read_mesh, write_obj, Format};
//! let off = b"OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
//! let tet = read_mesh(off, None).unwrap(); // format sniffed from the `OFF` header
//! assert_eq!((tet.positions.len(), tet.triangles.len()), (4, 4));
//! let obj = write_obj(&tet.positions, &tet.triangles);
//! assert_eq!(read_mesh(obj.as_bytes(), Some(Format::Obj)).unwrap(), tet);
//! ```

mod obj;
mod off;
mod ply;
mod stl;
mod text;
mod write;

#[cfg(test)]
mod fuzz_tests;

pub use obj::read_obj;
pub use off::read_off;
pub use ply::read_ply;
pub use stl::read_stl;
pub use write::{write_obj, write_obj_with_header};

use crate::mesh::IndexedMesh;
use std::fmt;

/// A supported mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Wavefront OBJ (text).
    Obj,
    /// Object File Format (text).
    Off,
    /// Stereolithography, ASCII or binary.
    Stl,
    /// Stanford polygon file, ascii or binary.
    Ply,
}

impl Format {
    /// Every format, in a fixed order.
    pub const ALL: [Format; 4] = [Format::Obj, Format::Off, Format::Stl, Format::Ply];

    /// The format named `name`: `"obj"`, `"off"`, `"stl"` or `"ply"`, in any
    /// case and with an optional leading dot (`".OBJ"`). `None` otherwise.
    pub fn from_name(name: &str) -> Option<Format> {
        let name = name.trim();
        let name = name.strip_prefix('.').unwrap_or(name);
        Format::ALL.into_iter().find(|f| f.extension().eq_ignore_ascii_case(name))
    }

    /// The format of a file name or path by its extension (`"models/Cube.OBJ"`
    /// → `Obj`); a bare name or extension is accepted too. `None` if the
    /// extension is missing or unknown.
    pub fn from_path(path: &str) -> Option<Format> {
        let file = path.rsplit(['/', '\\']).next().unwrap_or(path);
        match file.rsplit_once('.') {
            Some((_, ext)) => Format::from_name(ext),
            None => Format::from_name(file),
        }
    }

    /// The lowercase file extension, which is also the name [`Format::from_name`] accepts.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Off => "off",
            Format::Stl => "stl",
            Format::Ply => "ply",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Obj => "OBJ",
            Format::Off => "OFF",
            Format::Stl => "STL",
            Format::Ply => "PLY",
        })
    }
}

/// Why a file could not be read.
///
/// `line` (1-based) is set for text content, `byte_offset` (0-based) for
/// binary content; at most one of the two is set, and neither when the
/// problem is the file as a whole (for example an unrecognised format).
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    /// The format being read, if known.
    pub format: Option<Format>,
    /// 1-based line number where reading stopped (text formats).
    pub line: Option<usize>,
    /// 0-based byte offset where reading stopped (binary formats).
    pub byte_offset: Option<usize>,
    /// What was wrong, for a human.
    pub message: String,
}

impl ParseError {
    /// An error at 1-based `line` of a text file.
    pub fn at_line(format: Format, line: usize, message: impl Into<String>) -> Self {
        ParseError { format: Some(format), line: Some(line), byte_offset: None, message: message.into() }
    }

    /// An error at 0-based `offset` of a binary file.
    pub fn at_offset(format: Format, offset: usize, message: impl Into<String>) -> Self {
        ParseError { format: Some(format), line: None, byte_offset: Some(offset), message: message.into() }
    }

    /// The stable machine-readable code of every parse error, `"parse_error"`
    /// (the same as [`crate::Error::code`] for [`crate::Error::Parse`]).
    pub fn code(&self) -> &'static str {
        "parse_error"
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.format {
            Some(format) => write!(f, "{format} parse error")?,
            None => write!(f, "parse error")?,
        }
        if let Some(line) = self.line {
            write!(f, " at line {line}")?;
        }
        if let Some(offset) = self.byte_offset {
            write!(f, " at byte {offset}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ParseError {}

/// Guesses the format of file content, or `None` if it matches none.
///
/// - PLY: starts with the magic line `ply`.
/// - OFF: the first token (after `#` comment lines) is an OFF header keyword
///   such as `OFF`, `COFF` or `NOFF`.
/// - STL: binary when the 80-byte header's facet count matches the length
///   exactly (even if the header begins with `solid`); ASCII when it starts
///   with `solid` and looks like text; binary (probably truncated) when it
///   is ≥ 84 bytes of non-text that matches nothing else.
/// - OBJ: the first statement is an OBJ keyword (`v`, `f`, `o`, `g`, `mtllib`, …).
pub fn sniff_format(bytes: &[u8]) -> Option<Format> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if ply::has_magic(bytes) {
        return Some(Format::Ply);
    }
    if stl::is_exact_binary(bytes) {
        return Some(Format::Stl);
    }
    let first = text::first_statement_token(bytes);
    if let Some(tok) = first {
        if off::is_header_keyword(tok) {
            return Some(Format::Off);
        }
    }
    if stl::looks_ascii(bytes) {
        return Some(Format::Stl);
    }
    if let Some(tok) = first {
        if obj::is_keyword(tok) {
            return Some(Format::Obj);
        }
    }
    if stl::looks_binary(bytes) {
        return Some(Format::Stl);
    }
    None
}

/// Reads a mesh from file content in `format`, or in the format
/// [`sniff_format`] recognises when `format` is `None`.
///
/// # Errors
/// A [`ParseError`] when the format cannot be recognised, or when the bytes
/// are not a valid file of that format (bad syntax, unparsable numbers,
/// indices naming no vertex, truncated data, non-UTF-8 text).
pub fn read_mesh(bytes: &[u8], format: Option<Format>) -> Result<IndexedMesh, ParseError> {
    let format = match format.or_else(|| sniff_format(bytes)) {
        Some(f) => f,
        None => {
            return Err(ParseError {
                format: None,
                line: None,
                byte_offset: None,
                message: "cannot tell the file format from its content (expected OBJ, OFF, STL or PLY)".into(),
            })
        }
    };
    match format {
        Format::Obj => read_obj(bytes),
        Format::Off => read_off(bytes),
        Format::Stl => read_stl(bytes),
        Format::Ply => read_ply(bytes),
    }
}

/// A `Vec::with_capacity` bound: at most `claimed` elements, and at most
/// as many as `remaining_bytes` could encode at `min_bytes_each` per element,
/// so a lying header cannot make us allocate more than the file's size.
pub(crate) fn capped_capacity(claimed: u64, remaining_bytes: usize, min_bytes_each: usize) -> usize {
    let by_bytes = remaining_bytes / min_bytes_each.max(1);
    usize::try_from(claimed).unwrap_or(usize::MAX).min(by_bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_names_and_paths() {
        assert_eq!(Format::from_name("OBJ"), Some(Format::Obj));
        assert_eq!(Format::from_name(".ply"), Some(Format::Ply));
        assert_eq!(Format::from_name("Stl"), Some(Format::Stl));
        assert_eq!(Format::from_name("off"), Some(Format::Off));
        assert_eq!(Format::from_name("obj2"), None);
        assert_eq!(Format::from_path("dir.v2/Cube.OFF"), Some(Format::Off));
        assert_eq!(Format::from_path("C:\\meshes\\a.stl"), Some(Format::Stl));
        assert_eq!(Format::from_path("ply"), Some(Format::Ply));
        assert_eq!(Format::from_path("archive.obj.gz"), None);
        assert_eq!(Format::from_path("noext"), None);
        for f in Format::ALL {
            assert_eq!(Format::from_name(f.extension()), Some(f));
        }
    }

    #[test]
    fn error_display_and_code() {
        let e = ParseError::at_line(Format::Obj, 7, "bad index");
        assert_eq!(e.to_string(), "OBJ parse error at line 7: bad index");
        assert_eq!(e.code(), "parse_error");
        let e = ParseError::at_offset(Format::Stl, 134, "truncated");
        assert_eq!(e.to_string(), "STL parse error at byte 134: truncated");
    }

    #[test]
    fn sniffing() {
        assert_eq!(sniff_format(b"ply\nformat ascii 1.0\n"), Some(Format::Ply));
        assert_eq!(sniff_format(b"# c\nOFF\n0 0 0\n"), Some(Format::Off));
        assert_eq!(sniff_format(b"COFF\n"), Some(Format::Off));
        assert_eq!(sniff_format(b"# made by hand\n\nv 0 0 0\n"), Some(Format::Obj));
        assert_eq!(sniff_format(b"mtllib a.mtl\n"), Some(Format::Obj));
        assert_eq!(sniff_format(b"solid cube\nfacet normal 0 0 1\n"), Some(Format::Stl));
        assert_eq!(sniff_format(b"hello world\n"), None);
        assert_eq!(sniff_format(b""), None);
        // A binary STL whose header begins with "solid" is still binary.
        let mut bin = b"solid but binary".to_vec();
        bin.resize(80, 0);
        bin.extend_from_slice(&1u32.to_le_bytes());
        bin.extend_from_slice(&[0u8; 50]);
        assert_eq!(sniff_format(&bin), Some(Format::Stl));
        assert!(stl::is_exact_binary(&bin));
    }

    #[test]
    fn unknown_format_is_an_error() {
        let e = read_mesh(b"hello world\n", None).unwrap_err();
        assert_eq!((e.format, e.line, e.byte_offset), (None, None, None));
    }

    #[test]
    fn capacity_is_capped_by_bytes() {
        assert_eq!(capped_capacity(1_000_000_000_000, 600, 6), 100);
        assert_eq!(capped_capacity(5, 600, 6), 5);
        assert_eq!(capped_capacity(u64::MAX, 10, 0), 10);
    }
}

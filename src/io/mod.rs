//! Mesh file readers and writers. (Being written: this stub fixes the interface.)

use crate::mesh::IndexedMesh;
use std::fmt;

/// A supported mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Obj,
    Off,
    Stl,
    Ply,
}

/// Why a file could not be read.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    pub format: Option<Format>,
    pub line: Option<usize>,
    pub byte_offset: Option<usize>,
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.message)
    }
}
impl std::error::Error for ParseError {}

impl Format {
    pub fn from_name(_name: &str) -> Option<Format> {
        None
    }
}

impl Format {
    pub fn from_path(_path: &str) -> Option<Format> {
        None
    }
}

pub fn sniff_format(_bytes: &[u8]) -> Option<Format> {
    None
}

pub fn read_mesh(_bytes: &[u8], _format: Option<Format>) -> Result<IndexedMesh, ParseError> {
    Err(ParseError { format: None, line: None, byte_offset: None, message: "not yet".into() })
}

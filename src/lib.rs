//! # ricciquad
//!
//! Feature-preserving quadrilateral meshing after "Feature Preserving
//! Parameterization for Quadrilateral Mesh Generation Based on Ricci Flow and
//! Cross Field". The folders are the pipeline:
//!
//! ```text
//!  io ──► mesh ──► features ──► field ──► ricci ──► cut ──► param ──► quad
//!  read   halfedge  sharp edges  4-RoSy    flat      disk    seamless  extract
//!  files  + checks  + corners    cross     metric    + lay   integer   + report
//!                                field     w/ cones  out     grid map
//! ```
//!
//! `sparse` is the linear algebra every stage solves with (a sparse LDLᵀ);
//! `wasm` is the JavaScript boundary, `bin/ricciquad` the command line.
//! See `docs/ARCHITECTURE.md` for the data flowing between stages and the
//! invariants each one guarantees.

pub mod clock;
pub mod cut;
pub mod error;
pub mod features;
pub mod field;
pub mod input;
pub mod io;
pub mod mesh;
pub mod param;
pub mod pipeline;
pub mod quad;
pub mod repair;
pub mod retess;
pub mod ricci;
pub mod sizing;
pub mod sparse;
pub mod summary;

// Browser glue only: wasm32-wasip1 (the benchmark under Node's WASI) has no JS host.
#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
pub mod wasm;

pub use error::Error;

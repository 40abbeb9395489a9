//! Options of the Ricci flow solver.

use crate::mesh::VertexId;
use serde::Serialize;

/// How the additive constant of `u` is fixed. The curvature K(u) and the
/// energy are invariant under u ↦ u + c (a global scaling of the metric, by
/// Gauss–Bonnet of the targets), so the Newton system is solved with one
/// vertex pinned and the chosen normalization is applied to the result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[non_exhaustive]
pub enum Gauge {
    /// Σ_v u_v = 0 (the paper's regularization, §3.2). Scaling the input by
    /// s leaves u unchanged and scales the output lengths by s.
    ZeroMean,
    /// u_v = 0 at the given vertex.
    Pin(VertexId),
    /// The flat metric has total area 1. Scaling the input by s shifts u by
    /// −log s and leaves the output lengths unchanged.
    UnitArea,
}

/// Options of [`ricci_flow`](super::ricci_flow); build from [`RicciOptions::DEFAULT`]
/// with the `with_*` setters.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[non_exhaustive]
pub struct RicciOptions {
    /// Stop when max_v |K̄_v − K_v| falls below this (radians). Default 1e-9; must be > 0.
    pub tolerance: f64,
    /// Newton iterations before giving up with `NotConverged`. Default 200.
    pub max_iterations: usize,
    /// Keep the triangulation intrinsically Delaunay by Ptolemy flips (the
    /// "dynamic" Ricci flow). Default true; false runs the classic fixed
    /// triangulation flow, which fails on meshes with slivers.
    pub flips: bool,
    /// Normalization of u. Default [`Gauge::ZeroMean`].
    pub gauge: Gauge,
    /// Largest accepted |Σ K̄ − 2πχ| of the targets. Default 1e-12.
    pub gauss_bonnet_tolerance: f64,
}

impl RicciOptions {
    /// The defaults listed on each field.
    pub const DEFAULT: RicciOptions = RicciOptions {
        tolerance: 1e-9,
        max_iterations: 200,
        flips: true,
        gauge: Gauge::ZeroMean,
        gauss_bonnet_tolerance: 1e-12,
    };

    /// Sets [`Self::tolerance`].
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }
    /// Sets [`Self::max_iterations`].
    pub fn with_max_iterations(mut self, iterations: usize) -> Self {
        self.max_iterations = iterations;
        self
    }
    /// Sets [`Self::flips`].
    pub fn with_flips(mut self, flips: bool) -> Self {
        self.flips = flips;
        self
    }
    /// Sets [`Self::gauge`].
    pub fn with_gauge(mut self, gauge: Gauge) -> Self {
        self.gauge = gauge;
        self
    }
    /// Sets [`Self::gauss_bonnet_tolerance`].
    pub fn with_gauss_bonnet_tolerance(mut self, tolerance: f64) -> Self {
        self.gauss_bonnet_tolerance = tolerance;
        self
    }
}

impl Default for RicciOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

//! Chart transitions of an integer-grid map: `uv' = R^k·uv + t`, with `R`
//! the rotation by π/2 counter-clockwise (Bommes et al. 2009, §3: the
//! transition functions across a seam are grid automorphisms).

use serde::{Deserialize, Serialize};

/// `R^k` as a 2×2 matrix (rotation by k·π/2 counter-clockwise).
pub fn rotation(k: u8) -> [[f64; 2]; 2] {
    match k % 4 {
        0 => [[1.0, 0.0], [0.0, 1.0]],
        1 => [[0.0, -1.0], [1.0, 0.0]],
        2 => [[-1.0, 0.0], [0.0, -1.0]],
        _ => [[0.0, 1.0], [-1.0, 0.0]],
    }
}

/// `R^k·x`, exact (coordinates are only swapped and negated).
pub fn rotate(k: u8, x: [f64; 2]) -> [f64; 2] {
    match k % 4 {
        0 => x,
        1 => [-x[1], x[0]],
        2 => [-x[0], -x[1]],
        _ => [x[1], -x[0]],
    }
}

/// The map between the charts of the two faces of an edge: `uv' = R^k·uv + t`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// `k`: `R^k` rotates by `k·π/2` counter-clockwise; `0..4`.
    pub rotation: u8,
    /// `t`: integers (to 1e-9) after quantization.
    pub translation: [f64; 2],
}

impl Transition {
    /// `uv' = uv`.
    pub const IDENTITY: Transition = Transition { rotation: 0, translation: [0.0, 0.0] };

    /// `R^k·d` (a direction: no translation).
    pub fn rotate(&self, d: [f64; 2]) -> [f64; 2] {
        rotate(self.rotation, d)
    }
    /// `R^k·p + t`.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let q = rotate(self.rotation, p);
        [q[0] + self.translation[0], q[1] + self.translation[1]]
    }
    /// The map back: `uv = R^{-k}·uv' − R^{-k}·t`.
    pub fn inverse(&self) -> Transition {
        let k = (4 - self.rotation % 4) % 4;
        let t = rotate(k, self.translation);
        Transition { rotation: k, translation: [-t[0], -t[1]] }
    }
    /// `self ∘ other`: first `other`, then `self`.
    pub fn compose(&self, other: &Transition) -> Transition {
        let t = self.rotate(other.translation);
        Transition {
            rotation: (self.rotation + other.rotation) % 4,
            translation: [t[0] + self.translation[0], t[1] + self.translation[1]],
        }
    }
}

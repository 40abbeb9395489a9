//! Milnor's Lobachevsky function Л(θ) = −∫₀^θ log|2 sin t| dt, the building
//! block of the discrete conformal energy (Springborn, Schröder, Pinkall 2008, §4).
//!
//! Л is odd and π-periodic, so it suffices to evaluate it on [0, π/2]. There,
//! from sin t = t·Π_k (1 − t²/(k²π²)),
//!
//! ```text
//! log(2 sin t) = log(2t) − Σ_{n≥1} ζ(2n)/(n π^{2n}) · t^{2n}
//! Л(θ)         = θ(1 − log 2θ) + Σ_{n≥1} ζ(2n)/(n(2n+1) π^{2n}) · θ^{2n+1}
//! ```
//!
//! whose terms shrink like 4⁻ⁿ on [0, π/2]; [`TERMS`] terms reach 1e-18.

use std::f64::consts::PI;

/// Number of series terms: 4⁻³⁰ ≈ 1e-18 is far below f64 resolution of Л.
const TERMS: usize = 30;

/// `c[n−1] = ζ(2n)/π^{2n}`, from c₁ = 1/6 and the convolution identity
/// Σ_{k=1}^{n−1} ζ(2k) ζ(2n−2k) = (n + ½) ζ(2n) (exact rational recurrence,
/// so no slowly converging ζ sums are needed).
const fn zeta_over_pi_powers() -> [f64; TERMS] {
    let mut c = [0.0; TERMS];
    c[0] = 1.0 / 6.0;
    let mut n = 2;
    while n <= TERMS {
        let mut sum = 0.0;
        let mut k = 1;
        while k < n {
            sum += c[k - 1] * c[n - k - 1];
            k += 1;
        }
        c[n - 1] = sum / (n as f64 + 0.5);
        n += 1;
    }
    c
}

/// Series coefficients `ζ(2n)/(n(2n+1)π^{2n})` for θ^{2n+1}.
const fn series_coefficients() -> [f64; TERMS] {
    let c = zeta_over_pi_powers();
    let mut a = [0.0; TERMS];
    let mut n = 1;
    while n <= TERMS {
        a[n - 1] = c[n - 1] / ((n * (2 * n + 1)) as f64);
        n += 1;
    }
    a
}

const COEFFICIENTS: [f64; TERMS] = series_coefficients();

/// Л(θ) = −∫₀^θ log|2 sin t| dt, accurate to a few ulps of 1 for every finite θ
/// (NaN for non-finite θ). Л(0) = Л(π/2) = 0; its maximum is Л(π/6) ≈ 0.5074708.
pub fn lobachevsky(theta: f64) -> f64 {
    if !theta.is_finite() {
        return f64::NAN;
    }
    // Reduce to [−π/2, π/2] by π-periodicity, then to [0, π/2] by oddness.
    let reduced = theta - PI * (theta / PI).round();
    let (sign, t) = if reduced < 0.0 { (-1.0, -reduced) } else { (1.0, reduced) };
    if t == 0.0 {
        return 0.0;
    }
    let t2 = t * t;
    // Horner in t² for Σ a_n t^{2n}, then times t.
    let mut series = 0.0;
    for &a in COEFFICIENTS.iter().rev() {
        series = series * t2 + a;
    }
    series *= t2 * t;
    sign * (t * (1.0 - (2.0 * t).ln()) + series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // Л(θ) = ½ Cl₂(2θ): Л(π/4) = G/2 (Catalan's constant), Л(π/6) = ½ Cl₂(π/3)
        // (half of Gieseking's constant).
        let catalan = 0.915_965_594_177_219_f64;
        let gieseking = 1.014_941_606_409_653_6_f64;
        assert!((lobachevsky(PI / 4.0) - catalan / 2.0).abs() < 1e-15);
        assert!((lobachevsky(PI / 6.0) - gieseking / 2.0).abs() < 1e-15);
        assert_eq!(lobachevsky(0.0), 0.0);
        assert!(lobachevsky(PI / 2.0).abs() < 1e-15);
        assert!(lobachevsky(PI).abs() < 1e-15);
    }

    #[test]
    fn symmetries() {
        for &t in &[0.1, 0.7, 1.3, 2.9] {
            assert!((lobachevsky(-t) + lobachevsky(t)).abs() < 1e-15);
            assert!((lobachevsky(t + PI) - lobachevsky(t)).abs() < 1e-14);
            // Duplication: Л(2θ) = 2Л(θ) + 2Л(θ + π/2).
            let dup = 2.0 * lobachevsky(t) + 2.0 * lobachevsky(t + PI / 2.0);
            assert!((lobachevsky(2.0 * t) - dup).abs() < 1e-14);
        }
    }

    #[test]
    fn derivative_is_minus_log_two_sine() {
        for &t in &[1e-3_f64, 0.2, 0.9, 1.5, 2.5, 3.1] {
            let h = 1e-4 * t.min(1.0);
            // Fourth-order central difference.
            let d = (-lobachevsky(t + 2.0 * h) + 8.0 * lobachevsky(t + h) - 8.0 * lobachevsky(t - h)
                + lobachevsky(t - 2.0 * h))
                / (12.0 * h);
            assert!((d + (2.0 * t.sin()).ln()).abs() < 1e-8, "t = {t}: {d}");
        }
    }
}

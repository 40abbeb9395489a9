//! Linear equality constraints by elimination (the variable substitution of
//! Bommes, Zimmer, Kobbelt 2009, §4, done as sparse Gaussian elimination).
//!
//! Every constraint row `Σ a_j z_j = b` is first rewritten in the variables
//! that are still free, then solved for one of them (the *pivot*), which
//! becomes dependent: `z_p = Σ c_j z_j + d`. The pivot is chosen so that
//! integer variables stay free as long as possible: a row with any real
//! variable pivots on the real one with the largest |a|; a row of integer
//! variables pivots on one whose coefficient divides all the others
//! (`divisor_pivot`). A real variable pivoted with coefficient 2 (a corner
//! fixed by a half-turn) leaves halves in later rows, which the divisibility
//! rule absorbs. Substitutions compound, though: on a fine enough cut an
//! all-integer row can reach coefficients like `8a + 3b + 6c − 2d = 0`,
//! none of which divides the others, and a plain pivot there would make an
//! integer variable a fractional combination of others. Such a row is
//! reduced by unimodular substitutions instead (the Euclidean algorithm on
//! its coefficients, `integer_row_by_euclid`): a new integer variable `w`
//! replaces the smallest-coefficient variable, `z_p = w − Σ q_j z_j`, which
//! leaves the remainders as coefficients, until one coefficient divides the
//! rest. So an integer variable only ever depends on other integer
//! variables with integer coefficients: rounding the free integer
//! variables makes every integer variable an exact integer.
//!
//! What remains is an unconstrained least-squares problem in the free
//! variables, which is SPD once the gauge (one point) is fixed.

use crate::error::Error;

/// Whether `x` is an integer (to rounding).
fn integral(x: f64) -> bool {
    (x - x.round()).abs() < 1e-9
}

/// The pivot of a row of integer variables only: one whose coefficient `a`
/// divides every other coefficient and the constant, so that
/// `z_p = −(Σ_rest + d)/a` has integer coefficients (the smallest such |a|);
/// `None` when no coefficient does.
/// A real variable eliminated earlier with coefficient 2 (a corner fixed by
/// a half-turn transition, `x = t/2`) leaves rows like `t/2 − c = 0`:
/// pivoting on `c` (|a| = 1) would give `c = t/2`, a half-integer iso value
/// once `t` is rounded odd; pivoting on `t` gives `t = 2c`.
fn divisor_pivot(row: &Affine) -> Option<(u32, f64)> {
    let divides = |a: f64| row.terms.iter().all(|&(_, c)| integral(c / a)) && integral(row.constant / a);
    row.terms.iter().filter(|&&(_, a)| divides(a)).min_by(|x, y| x.1.abs().total_cmp(&y.1.abs())).copied()
}

/// The pivot of an all-integer row that no unimodular reduction can make
/// integral (its constant is not a multiple of its coefficients' gcd, or its
/// coefficients are not rational with a power-of-two denominator): one with
/// |a| = 1, else the largest. An integer variable then takes a fractional
/// value, which [`crate::param::Parameterization::validate`] reports.
fn fallback_pivot(row: &Affine) -> (u32, f64) {
    row.terms
        .iter()
        .find(|&&(_, a)| (a.abs() - 1.0).abs() < 1e-12)
        .or_else(|| row.terms.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())))
        .copied()
        .expect("non-empty row")
}

/// An affine expression `Σ c_j z_j + d` over variable indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Affine {
    /// `(variable, coefficient)` pairs, each variable at most once.
    pub terms: Vec<(u32, f64)>,
    /// The constant `d`.
    pub constant: f64,
}

impl Affine {
    /// The expression `z_v`.
    pub fn var(v: u32) -> Self {
        Affine { terms: vec![(v, 1.0)], constant: 0.0 }
    }
    /// Adds `scale · other` to `self`, merging equal variables.
    pub fn add_scaled(&mut self, other: &Affine, scale: f64) {
        self.constant += scale * other.constant;
        for &(v, c) in &other.terms {
            match self.terms.iter_mut().find(|(w, _)| *w == v) {
                Some(t) => t.1 += scale * c,
                None => self.terms.push((v, scale * c)),
            }
        }
    }
    /// Drops terms whose coefficient vanished (to `1e-12`).
    fn compact(&mut self) {
        self.terms.retain(|&(_, c)| c.abs() > 1e-12);
    }
    /// Evaluates with the values of the variables.
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(v, c)| c * values[v as usize]).sum::<f64>()
    }
}

/// Variables, their integrality, and the eliminations done so far.
#[derive(Clone, Debug)]
pub struct Eliminator {
    dependent: Vec<Option<Affine>>,
    integer: Vec<bool>,
}

impl Eliminator {
    /// `count` free real variables.
    pub fn new(count: usize) -> Self {
        Eliminator { dependent: vec![None; count], integer: vec![false; count] }
    }
    /// Adds a new free variable, returning its index.
    pub fn add_variable(&mut self, integer: bool) -> u32 {
        self.dependent.push(None);
        self.integer.push(integer);
        (self.dependent.len() - 1) as u32
    }
    /// Number of variables, free and dependent.
    pub fn len(&self) -> usize {
        self.dependent.len()
    }
    /// True when there are no variables.
    pub fn is_empty(&self) -> bool {
        self.dependent.is_empty()
    }
    /// Marks variable `v` as integer. Call before adding rows that involve it.
    pub fn set_integer(&mut self, v: u32) {
        self.integer[v as usize] = true;
    }
    /// True when `v` must take an integer value.
    pub fn is_integer(&self, v: u32) -> bool {
        self.integer[v as usize]
    }
    /// True when `v` has not been eliminated.
    pub fn is_free(&self, v: u32) -> bool {
        self.dependent[v as usize].is_none()
    }

    /// `v` in terms of free variables only. Stored expressions are updated
    /// in place (path compression), so repeated calls are cheap.
    pub fn resolve(&mut self, v: u32) -> Affine {
        let Some(expr) = self.dependent[v as usize].clone() else { return Affine::var(v) };
        if expr.terms.iter().all(|&(w, _)| self.is_free(w)) {
            return expr;
        }
        let mut out = Affine { terms: Vec::with_capacity(expr.terms.len()), constant: expr.constant };
        for &(w, c) in &expr.terms {
            let sub = self.resolve(w);
            out.add_scaled(&sub, c);
        }
        out.compact();
        self.dependent[v as usize] = Some(out.clone());
        out
    }

    /// Every variable's value, from the values of the free ones in
    /// `values` (indexed by variable; dependent entries are ignored).
    pub fn evaluate(&mut self, values: &[f64]) -> Vec<f64> {
        (0..self.len() as u32).map(|v| self.resolve(v).eval(values)).collect()
    }

    /// Adds the row `Σ a_j z_j = rhs`. Returns `true` when it eliminated a
    /// variable, `false` when it was redundant.
    ///
    /// # Errors
    /// [`Error::Internal`] when the row contradicts earlier ones (its reduced
    /// form is `0 = c` with |c| > `1e-9`).
    pub fn add_row(&mut self, terms: &[(u32, f64)], rhs: f64) -> Result<bool, Error> {
        let mut row = Affine { terms: Vec::with_capacity(terms.len() + 2), constant: -rhs };
        for &(v, a) in terms {
            let sub = self.resolve(v);
            row.add_scaled(&sub, a);
        }
        row.compact();
        if row.terms.is_empty() {
            if row.constant.abs() > 1e-9 {
                return Err(Error::Internal {
                    stage: "param",
                    message: format!("inconsistent constraint (residual {:.3e})", row.constant),
                });
            }
            return Ok(false);
        }
        let real = row
            .terms
            .iter()
            .filter(|&&(v, _)| !self.integer[v as usize])
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .copied();
        let (pivot, a) = match real {
            Some(pivot) => pivot,
            None => match divisor_pivot(&row) {
                Some(pivot) => pivot,
                None => {
                    row = self.integer_row_by_euclid(row);
                    divisor_pivot(&row).unwrap_or_else(|| fallback_pivot(&row))
                }
            },
        };
        // a·z_p + Σ_rest + constant = 0  ⇒  z_p = −(Σ_rest + constant)/a.
        let expr = Affine {
            terms: row.terms.iter().filter(|&&(v, _)| v != pivot).map(|&(v, c)| (v, -c / a)).collect(),
            constant: -row.constant / a,
        };
        self.dependent[pivot as usize] = Some(expr);
        Ok(true)
    }

    /// Rewrites an all-integer row none of whose coefficients divides the
    /// others into an equivalent one where one does (unless the row has no
    /// integer solution), by the Euclidean algorithm on its coefficients:
    /// scaled to integers, the variable `z_p` of the smallest coefficient
    /// `a` is replaced by a new integer variable `w`, `z_p = w − Σ q_j z_j`
    /// with `q_j = round(a_j / a)` (a unimodular change of variables, so the
    /// integer solutions are the same), which leaves `a·w + Σ (a_j − q_j·a)
    /// z_j + d = 0`: every remainder is at most |a|/2, so the smallest
    /// coefficient shrinks until it divides the rest.
    fn integer_row_by_euclid(&mut self, row: Affine) -> Affine {
        // Halves come from half-turn fixed points (see the module docs), so
        // the denominators are powers of two.
        let Some(scale) = (0..=20).map(|k| f64::from(1u32 << k)).find(|&s| {
            row.terms.iter().all(|&(_, c)| integral(c * s)) && integral(row.constant * s)
        }) else {
            return row;
        };
        let mut row = Affine {
            terms: row.terms.iter().map(|&(v, c)| (v, (c * scale).round())).collect(),
            constant: (row.constant * scale).round(),
        };
        while divisor_pivot(&row).is_none() {
            let Some(&(p, a)) = row.terms.iter().min_by(|x, y| x.1.abs().total_cmp(&y.1.abs())) else { break };
            if row.terms.iter().all(|&(_, c)| integral(c / a)) {
                break; // a divides the coefficients but not the constant: no integer solution.
            }
            let w = self.add_variable(true);
            let mut substitute = Affine::var(w);
            let mut next = Affine { terms: vec![(w, a)], constant: row.constant };
            for &(v, c) in row.terms.iter().filter(|&&(v, _)| v != p) {
                let q = (c / a).round();
                if q != 0.0 {
                    substitute.terms.push((v, -q));
                }
                if c - q * a != 0.0 {
                    next.terms.push((v, c - q * a));
                }
            }
            self.dependent[p as usize] = Some(substitute);
            row = next;
        }
        row
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A corner fixed by a half-turn, `x = −x + t`, makes the real `x` equal
    /// `t/2`; an iso-line `x = c` through it must then pivot on `t`
    /// (`t = 2c`), so that any integer `c` gives an integer `t`, and not on
    /// `c` (`c = t/2`, a half-integer for odd `t`).
    #[test]
    fn a_half_turn_fixed_point_on_an_iso_line_keeps_integers_integral() {
        let mut elim = Eliminator::new(0);
        let x = elim.add_variable(false);
        let t = elim.add_variable(true);
        let c = elim.add_variable(true);
        assert!(elim.add_row(&[(x, 2.0), (t, -1.0)], 0.0).unwrap());
        assert!(elim.add_row(&[(x, 1.0), (c, -1.0)], 0.0).unwrap());
        assert!(elim.is_free(c) && !elim.is_free(t), "t depends on c");
        let mut values = vec![0.0; 3];
        values[c as usize] = 3.0;
        let all = elim.evaluate(&values);
        assert_eq!((all[x as usize], all[t as usize]), (3.0, 6.0));
    }

    /// A row like `8a + 1.5b + 6c − 2d + 4e = 0` has no coefficient dividing the
    /// others; after the elimination every one of its variables must still
    /// be an integer combination of free integer variables, and the row must
    /// hold for any integer values of those.
    #[test]
    fn an_integer_row_without_a_dividing_coefficient_keeps_integers_integral() {
        let coefficients = [8.0, 1.5, 6.0, -2.0, 4.0];
        let mut elim = Eliminator::new(0);
        let vars: Vec<u32> = coefficients.iter().map(|_| elim.add_variable(true)).collect();
        let row: Vec<(u32, f64)> = vars.iter().zip(coefficients).map(|(&v, c)| (v, c)).collect();
        assert!(elim.add_row(&row, 0.0).unwrap());
        for &v in &vars {
            let e = elim.resolve(v);
            assert!(e.terms.iter().all(|&(w, c)| elim.is_integer(w) && elim.is_free(w) && integral(c)), "z{v} = {e:?}");
            assert!(integral(e.constant));
        }
        let mut seed = 7u64;
        for _ in 0..20 {
            let mut values = vec![0.0; elim.len()];
            for (v, value) in values.iter_mut().enumerate() {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                if elim.is_free(v as u32) {
                    *value = ((seed >> 33) % 21) as f64 - 10.0;
                }
            }
            let all = elim.evaluate(&values);
            let sum: f64 = row.iter().map(|&(v, c)| c * all[v as usize]).sum();
            assert!(sum.abs() < 1e-9, "row residual {sum}");
            assert!(all.iter().all(|&x| integral(x)));
        }
    }
}

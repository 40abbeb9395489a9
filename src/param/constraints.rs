//! Linear equality constraints by elimination (the variable substitution of
//! Bommes, Zimmer, Kobbelt 2009, §4, done as sparse Gaussian elimination).
//!
//! Every constraint row `Σ a_j z_j = b` is first rewritten in the variables
//! that are still free, then solved for one of them (the *pivot*), which
//! becomes dependent: `z_p = Σ c_j z_j + d`. The pivot is chosen so that
//! integer variables stay free as long as possible: a row with any real
//! variable pivots on the real one with the largest |a|; a row of integer
//! variables pivots on one whose coefficient divides all the others
//! (`integer_pivot`). All rows we build have coefficients in {0, ±1, ±2}
//! (rotations by kπ/2, translations, iso-lines); a real variable pivoted
//! with coefficient 2 leaves halves in later rows, which the divisibility
//! rule absorbs, so an integer variable only ever depends on other integer
//! variables with integer coefficients: rounding the free integer
//! variables makes every integer variable an exact integer.
//!
//! What remains is an unconstrained least-squares problem in the free
//! variables, which is SPD once the gauge (one point) is fixed.

use crate::error::Error;

/// The pivot of a row of integer variables only: one whose coefficient `a`
/// divides every other coefficient and the constant, so that
/// `z_p = −(Σ_rest + d)/a` has integer coefficients (the smallest such |a|).
/// A real variable eliminated earlier with coefficient 2 (a corner fixed by
/// a half-turn transition, `x = t/2`) leaves rows like `t/2 − c = 0`:
/// pivoting on `c` (|a| = 1) would give `c = t/2`, a half-integer iso value
/// once `t` is rounded odd; pivoting on `t` gives `t = 2c`. Without such a
/// coefficient, one with |a| = 1, else the largest.
fn integer_pivot(row: &Affine) -> u32 {
    let integral = |x: f64| (x - x.round()).abs() < 1e-9;
    let divides = |a: f64, constant: bool| {
        row.terms.iter().all(|&(_, c)| integral(c / a)) && (!constant || integral(row.constant / a))
    };
    let smallest = |constant: bool| {
        row.terms.iter().filter(|&&(_, a)| divides(a, constant)).min_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
    };
    smallest(true)
        .or_else(|| smallest(false))
        .or_else(|| row.terms.iter().find(|&&(_, a)| (a.abs() - 1.0).abs() < 1e-12))
        .or_else(|| row.terms.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())))
        .map(|&(v, _)| v)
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
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
        let pivot = match real {
            Some(&(v, _)) => v,
            None => integer_pivot(&row),
        };
        let a = row.terms.iter().find(|&&(v, _)| v == pivot).map(|&(_, a)| a).expect("pivot in row");
        // a·z_p + Σ_rest + constant = 0  ⇒  z_p = −(Σ_rest + constant)/a.
        let expr = Affine {
            terms: row.terms.iter().filter(|&&(v, _)| v != pivot).map(|&(v, c)| (v, -c / a)).collect(),
            constant: -row.constant / a,
        };
        self.dependent[pivot as usize] = Some(expr);
        Ok(true)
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
}

//! Dense output: the polynomial of the last accepted step, which answers every communication
//! point inside that step without integrating again (Hairer, Nørsett, Wanner, *Solving ODEs
//! I*, §II.6). The coefficients are those of SciPy's `solve_ivp`: the quartic of Dormand and
//! Prince 5(4) and the cubic Hermite polynomial of Bogacki–Shampine 3(2) in powers of
//! `θ = (s - from) / (to - from)`, and DOP853's polynomial of degree 7 in nested powers of
//! `θ` and `1 - θ`.

use super::{all_finite, StateCount};
use crate::fmu_state::Fields;

/// The form of the polynomial the held step keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// No step is held: the integrator's point is where the instance is.
    None,
    /// `y(θ) = y0 + θ (q1 + θ (q2 + ... θ q_rows))`, `rows` coefficient rows after `y0`.
    Powers { rows: usize },
    /// DOP853: `y(θ) = y0 + θ (f1 + (1 - θ) (f2 + θ (f3 + ... )))` over 7 rows after `y0`.
    Alternating,
}

impl Form {
    /// The forms an FMU state can carry, numbered as it carries them.
    const ALL: [Form; 5] = [
        Form::None,
        Form::Powers { rows: 3 },
        Form::Powers { rows: 4 },
        Form::Alternating,
        Form::Powers { rows: 2 },
    ];
}

/// The most coefficient rows of any form, `y0` included (DOP853's 8).
pub const MAX_ROWS: usize = 8;

impl Form {
    /// The coefficient rows of the form, `y0` included (none without a held step).
    fn rows(self) -> usize {
        match self {
            Form::None => 0,
            Form::Powers { rows } => rows + 1,
            Form::Alternating => MAX_ROWS,
        }
    }
}

/// The polynomial of the last accepted step from `from` to `to` (offsets from the origin of
/// time), or none, in the last rows of the integrator's one work array.
pub struct Held {
    pub form: Form,
    pub from: f64,
    pub to: f64,
    /// Rows of `n`: the polynomial is the last `MAX_ROWS` (its row 0 the state at `from`);
    /// the others, and the polynomial's own while no step is held, are the work arrays of
    /// the steps ([`Held::work`]): a held step ends where the next step starts, so no time
    /// a step is taken for needs it.
    work: Vec<f64>,
    /// Where the polynomial starts in `work`.
    first: usize,
    n: usize,
}

impl Held {
    /// A held step of `n` states in a work array of `rows` rows (at least `MAX_ROWS`).
    pub fn new(n: usize, rows: usize) -> Held {
        assert!(rows >= MAX_ROWS, "the polynomial takes {MAX_ROWS} rows");
        Held {
            form: Form::None,
            from: 0.0,
            to: 0.0,
            work: vec![0.0; rows * n],
            first: (rows - MAX_ROWS) * n,
            n,
        }
    }

    pub fn clear(&mut self) {
        self.form = Form::None;
    }

    /// Whether the polynomial answers the time `s`.
    pub fn covers(&self, s: f64) -> bool {
        self.form != Form::None && self.from <= s && s <= self.to
    }

    /// The whole work array, while no step is held; from [`Held::first`] on it is the
    /// polynomial the caller then makes (and sets `form`, `from` and `to` of).
    pub fn work(&mut self) -> &mut [f64] {
        debug_assert!(self.form == Form::None);
        &mut self.work
    }

    /// Where the polynomial's row 0 starts in the work array.
    pub fn first(&self) -> usize {
        self.first
    }

    /// The polynomial's `MAX_ROWS` rows.
    fn rows(&self) -> &[f64] {
        &self.work[self.first..]
    }

    fn rows_mut(&mut self) -> &mut [f64] {
        &mut self.work[self.first..]
    }

    /// Whether the rows of the polynomial's form are all finite.
    pub fn is_finite(&self) -> bool {
        all_finite(&self.rows()[..self.form.rows() * self.n])
    }

    /// The state at `s` into `out`; `S` counts the states (index loops of a known length).
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn evaluate<S: StateCount>(&self, s: f64, out: &mut [f64]) {
        let n = S::of(self.n);
        let out = &mut out[..n];
        let theta = (s - self.from) / (self.to - self.from);
        let rows = &self.work[self.first..self.first + MAX_ROWS * n];
        let row = |i: usize| &rows[i * n..(i + 1) * n];
        match self.form {
            Form::None => {}
            Form::Powers { rows } => {
                out.copy_from_slice(row(rows));
                for r in (1..rows).rev() {
                    let q = row(r);
                    for i in 0..n {
                        out[i] = q[i] + theta * out[i];
                    }
                }
            }
            Form::Alternating => {
                out.copy_from_slice(row(7));
                for r in (1..7).rev() {
                    // The factor of row r + 1: θ for odd rows, 1 - θ for even ones.
                    let factor = if r % 2 == 0 { theta } else { 1.0 - theta };
                    let f = row(r);
                    for i in 0..n {
                        out[i] = f[i] + factor * out[i];
                    }
                }
            }
        }
        let y0 = row(0);
        for i in 0..n {
            out[i] = y0[i] + theta * out[i];
        }
    }

    /// The work rows before the polynomial's, and the polynomial's rows.
    pub fn parts(&mut self) -> (&mut [f64], &mut [f64]) {
        self.work.split_at_mut(self.first)
    }

    /// The held step as fields of an FMU state. Without one, the polynomial's rows are
    /// zeros: the instance's hold what the last steps worked with (a failed trial may have
    /// left a non-finite value there), which no FMU state carries, and a state read into it
    /// leaves them be.
    pub fn fields(&mut self, f: &mut impl Fields) {
        f.member("held step form", &mut self.form, &Form::ALL);
        f.real("held step start", &mut self.from);
        f.real("held step end", &mut self.to);
        if self.form == Form::None {
            f.zeros("held step polynomial", MAX_ROWS * self.n, None);
        } else {
            f.reals("held step polynomial", self.rows_mut());
        }
    }
}

/// The cubic Hermite polynomial through `(y0, f0)` and `(y1, f1)` over a step `dt` into the
/// first four `rows` (the form `Powers { rows: 3 }`): the fallback when a method's own
/// polynomial is not finite.
pub fn hermite(rows: &mut [f64], y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64], dt: f64) {
    let n = y0.len();
    rows[..n].copy_from_slice(y0);
    for i in 0..n {
        let delta = y1[i] - y0[i];
        rows[n + i] = dt * f0[i];
        rows[2 * n + i] = 3.0 * delta - dt * (2.0 * f0[i] + f1[i]);
        rows[3 * n + i] = dt * (f0[i] + f1[i]) - 2.0 * delta;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::AnyCount;

    #[test]
    fn the_forms_evaluate_their_polynomials_and_the_hermite_one_its_end_points() {
        // Two work rows before the polynomial's eight.
        let mut held = Held::new(1, MAX_ROWS + 2);
        assert_eq!(held.first(), 2);
        // No states (a controller): nothing anywhere.
        assert_eq!(Held::new(0, MAX_ROWS + 2).first(), 0);
        held.work()[..2].copy_from_slice(&[f64::NAN, f64::NAN]);
        held.from = 1.0;
        held.to = 3.0;
        held.form = Form::Powers { rows: 2 };
        held.rows_mut()[..3].copy_from_slice(&[1.0, 2.0, 3.0]);
        held.rows_mut()[3] = f64::INFINITY;
        // Only the form's rows count.
        assert!(held.is_finite());
        let mut out = [0.0];
        held.evaluate::<AnyCount>(2.0, &mut out);
        // θ = 0.5: 1 + 0.5 (2 + 0.5 * 3).
        assert_eq!(out, [2.75]);
        held.form = Form::Alternating;
        assert!(!held.is_finite());
        held.rows_mut()
            .copy_from_slice(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        held.evaluate::<AnyCount>(2.0, &mut out);
        // 1 + θ (1 + (1-θ) θ (1-θ) θ (1-θ) θ) at θ = 0.5.
        assert_eq!(out, [1.0 + 0.5 * (1.0 + 0.5f64.powi(6))]);
        // y = t^3 on [0, 2]: the Hermite cubic is exact.
        held.from = 0.0;
        held.to = 2.0;
        hermite(held.parts().1, &[0.0], &[0.0], &[8.0], &[12.0], 2.0);
        held.form = Form::Powers { rows: 3 };
        for s in [0.0, 0.5, 1.3, 2.0] {
            held.evaluate::<AnyCount>(s, &mut out);
            assert!((out[0] - s * s * s).abs() < 1e-14, "{s}: {out:?}");
        }
        assert!(held.covers(2.0) && !held.covers(2.1));
        held.clear();
        assert!(!held.covers(1.0));
    }
}

//! Explicit embedded Runge–Kutta pairs with step-size control and dense output (Hairer,
//! Nørsett, Wanner, *Solving ODEs I*, §II.4 and §II.6): one engine for Ralston 3(2),
//! Bogacki–Shampine 3(2), Dormand–Prince 5(4) and DOP853, which differ only in their
//! [`Tableau`].
//!
//! - First same as last: the derivative at the end of an accepted step is the first stage of
//!   the next. Ralston 3(2)'s error estimate does not take it: a step of it that reaches the
//!   target leaves it unknown (the caller's next step evaluates it first, or the caller when
//!   it is read), so that a closed loop, whose host sets new inputs there, wastes nothing.
//! - The error of a step is measured in the RMS norm of `err_i / sc_i` with
//!   `sc_i = rtol * (nominal_i + max(|x_i|, |x_new_i|))` and accepted when at most 1.
//! - The next step is `h * clamp(0.9 * err^(-1/(q+1)), 0.2, 10)`, not larger after a
//!   rejection within the same step (the controller of SciPy's `solve_ivp`).
//! - Steps run until they reach a target time and may end past it (the caller then answers
//!   the target from the step's polynomial), but never past a limit: a step that would reach
//!   the limit lands exactly on it, one up to 1% longer than proposed rather than leaving a
//!   sliver (as `dopri5.f` does), and one landing on the target up to where the error is
//!   predicted to reach the tolerance.
//! - Times are offsets from an origin (the experiment's start), so that steps do not depend
//!   on the magnitude of t: a run from t0 = 1.7e9 s takes the steps of a run from 0.
//! - Finiteness is checked once per trial step, on the new state, its derivative and the
//!   error (a non-finite stage spreads into them); the error norm divides once per state.

use super::dense::{hermite, Form, Held};
use super::{all_finite, bs3, dop853, dopri5, StateCount, PAIR_COUNT};
use super::{Carried, Point, Rhs, SolverFailure, Statistics, MAX_INTERNAL_STEPS};

/// The embedded pairs, cheapest step first: Ralston 3(2), Bogacki–Shampine 3(2),
/// Dormand–Prince 5(4) and DOP853. A method is a set of their indices; `auto` chooses among
/// all four per step.
pub const PAIRS: [&Tableau; 4] = [
    &bs3::RALSTON,
    &bs3::TABLEAU,
    &dopri5::TABLEAU,
    &dop853::TABLEAU,
];

/// How much the step size a pair not chosen would propose grows per accepted step of
/// another (up to `MAX_FACTOR` times that step): a pair that was too inaccurate once is
/// tried again some steps later.
const STALE_GROWTH: f64 = 1.05;

/// The coefficients of an explicit embedded pair with `s = b.len()` stages.
pub struct Tableau {
    /// Nodes `c_i`, `s` of them.
    pub c: &'static [f64],
    /// Row `i` holds `a_ij` for `j < i`.
    pub a: &'static [&'static [f64]],
    /// Weights of the solution that is kept.
    pub b: &'static [f64],
    pub error: ErrorEstimate,
    /// The order `q` of the error estimate: the local error is O(h^(q+1)).
    pub error_order: u32,
    pub dense: DenseOutput,
}

/// How a pair estimates the local error from its stage derivatives: `s + 1` of them with
/// first same as last (the last one is the derivative at the end of the step), else `s`.
pub enum ErrorEstimate {
    /// `err = h * sum_j e_j k_j`, the difference of the two embedded solutions.
    Embedded(&'static [f64]),
    /// Hairer's DOP853 estimate: the 5th-order difference `e5`, damped where the 3rd-order
    /// one `e3` is much smaller: `err = |h| E5^2 / sqrt(n (E5^2 + 0.01 E3^2))`.
    Dop853 {
        e5: &'static [f64],
        e3: &'static [f64],
    },
}

/// How a pair interpolates inside its last accepted step (see [`super::dense`]).
pub enum DenseOutput {
    /// SciPy's matrix `P`: row `i` holds the weights of stage derivative `i` (the last row the
    /// end derivative's) in the coefficients of `θ, θ^2, ...`.
    Powers(&'static [&'static [f64]]),
    /// DOP853: three more stages (nodes `c`, rows `a` over every stage derivative before
    /// them) and the rows `d` of the polynomial over all 16.
    Dop853 {
        c: [f64; 3],
        a: [&'static [f64]; 3],
        d: [&'static [f64]; 4],
    },
}

/// No pair (an index of [`PAIRS`] that none has).
const NONE: usize = usize::MAX;
const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// `GROWTH_BOUND[p] = (SAFETY / MAX_FACTOR)^p`: at an error up to it, `SAFETY *
/// error^(-1/p)` is at least `MAX_FACTOR`.
const GROWTH_BOUND: [f64; 9] = {
    let mut bound = [1.0; 9];
    let mut p = 1;
    while p < bound.len() {
        bound[p] = bound[p - 1] * (SAFETY / MAX_FACTOR);
        p += 1;
    }
    bound
};
/// Rows of stage derivatives: DOP853's 12 stages and the end derivative.
const MAX_ROWS: usize = 13;
/// The most stage derivatives a polynomial weighs: DOP853's 16 (its 3 dense stages too).
const MAX_DENSE_WEIGHTS: usize = 16;
/// The work row of a trial's stage; DOP853's second error accumulator is the next.
const STAGE: usize = MAX_ROWS;
/// The work row of the stage of DOP853's dense stages, whose derivatives follow the step's
/// stage derivatives in rows 13 to 15 (as the polynomial's rows `d` weigh them).
const DENSE_STAGE: usize = MAX_DENSE_WEIGHTS;
/// Rows of the integrator's work array ([`Held`]'s): the stage derivatives, then the rows
/// above; the held polynomial is the last 8 (from row 9), written over the stage
/// derivatives as they are used up.
pub const WORK_ROWS: usize = DENSE_STAGE + 1;

/// The work arrays of the embedded pairs besides the integrator's one work array, which
/// holds their stage derivatives (rows 0 to 12 of the current trial step: row 0 is the
/// derivative at its start, row `s` the one at its end) and scratch rows ([`WORK_ROWS`]).
pub struct EmbeddedRk {
    /// The states' nominal values (the model's table).
    nominals: &'static [f64],
    /// The new state of a trial step; once accepted, the state at the step's start.
    next: Vec<f64>,
}

impl Tableau {
    /// The controller's factor `SAFETY * error^(-1/(q+1))`, not above `MAX_FACTOR`: no root
    /// is taken where the bound applies (steps far shorter than the error allows), and no
    /// `powf` for the pairs `auto` takes most (a [`cube_root`] for the 3rd-order pairs, three
    /// square roots for DOP853's eighth root).
    #[inline]
    fn growth(&self, error: f64) -> f64 {
        let order = self.error_order + 1;
        if error <= GROWTH_BOUND[order as usize] {
            return MAX_FACTOR;
        }
        let root = match order {
            3 => cube_root(error),
            8 => error.sqrt().sqrt().sqrt(),
            _ => error.powf(1.0 / order as f64),
        };
        smaller(SAFETY / root, MAX_FACTOR)
    }

    /// Whether the error estimate takes the derivative at the end of the step (first same
    /// as last); else the next step evaluates it at its start.
    fn fsal(&self) -> bool {
        match self.error {
            ErrorEstimate::Embedded(e) => e.len() > self.b.len(),
            ErrorEstimate::Dop853 { .. } => true,
        }
    }

    /// Evaluations `steps` steps take from a point whose derivative is known.
    fn evaluations(&self, steps: f64) -> f64 {
        let stages = self.b.len() as f64;
        if self.fsal() {
            steps * stages
        } else {
            steps * stages - 1.0
        }
    }
}

impl EmbeddedRk {
    pub fn new(nominals: &'static [f64]) -> EmbeddedRk {
        let n = nominals.len();
        EmbeddedRk {
            nominals,
            next: vec![0.0; n],
        }
    }

    /// Steps `point` on until it reaches `target`, never past `limit` (>= `target`): the
    /// last step lands exactly on `limit` when it would reach it, else it may end anywhere
    /// past `target`, and `held` is then its polynomial. Each step is taken with the pair of
    /// `pairs` (indices of [`PAIRS`]) that reaches the target (when landing) or covers time
    /// (else) with the fewest evaluations at the step sizes the pairs propose.
    /// `point.derivative` is known on entry and is the derivative at the point reached on
    /// return; on failure that point is the last accepted one. `S` counts the states.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn advance<S: StateCount>(
        &mut self,
        pairs: &[usize],
        rtol: f64,
        f: &mut impl Rhs,
        point: &mut Point,
        (target, limit): (f64, f64),
        carried: &mut Carried,
        statistics: &mut Statistics,
        held: &mut Held,
    ) -> Result<(), SolverFailure> {
        let n = S::of(point.x.len());
        // The held step ends at the point (none answers a time past it): its rows are the
        // steps' work arrays until the last step's polynomial replaces them.
        held.clear();
        if pairs.iter().any(|&m| carried.next_step[m] <= 0.0) {
            self.initial_step::<S>(
                pairs,
                rtol,
                f,
                point,
                target - point.at,
                carried,
                statistics,
                held,
            );
        }
        let landing = limit == target;
        // Steps not limited by the target take DOP853, the cheapest per unit of time at all
        // but loose tolerances, and far more accurate than its error estimate says: the
        // other pairs would answer the tolerance with a larger global error.
        let pairs = if landing {
            pairs
        } else {
            &pairs[pairs.len() - 1..]
        };
        // The work rows, fetched once for every trial (of a length known when `S` is).
        let work = &mut held.work()[..WORK_ROWS * n];
        let mut attempts = 0u64;
        // The pair whose last trial was refused, or NONE: an index, not an Option, whose
        // undefined payload the optimizer may compare before its tag (valgrind's memcheck
        // reports that as a jump on an uninitialised value).
        let mut rejected = NONE;
        let mut last_trial_non_finite = false;
        loop {
            let at = point.at;
            let remaining = limit - at;
            let pair = choose(pairs, &carried.next_step, remaining, landing);
            let tableau = PAIRS[pair];
            let stages = tableau.b.len();
            let proposed = carried.next_step[pair];
            let last = proposed * reach(landing) >= remaining;
            let step = if last { remaining } else { proposed };
            // A step shortened to land on the limit may be tiny; one cut down by the error
            // control may not be smaller than time since the origin can resolve (Hairer's
            // dopri5.f: 0.1 |h| <= |x| uround).
            if !last && step < 16.0 * f64::EPSILON * at.abs().max(target.abs()) {
                return Err(if last_trial_non_finite {
                    SolverFailure::NonFinite { time: at }
                } else {
                    SolverFailure::StepSizeUnderflow { time: at, step }
                });
            }
            attempts += 1;
            if attempts > MAX_INTERNAL_STEPS {
                return Err(SolverFailure::TooManySteps { time: at });
            }
            let s_next = if last { limit } else { at + step };
            // A pair without first same as last needs the derivative at the end only when a
            // step follows it here: at the target the caller decides (a host that sets new
            // inputs there makes it useless), and the next step evaluates it at its start.
            let end_derivative = tableau.fsal() || s_next != target;
            let span = (at, s_next);
            // Each pair's step with its coefficients as constants (the loops over its
            // stages unrolled, its zero weights gone).
            macro_rules! trial_of {
                ($tableau:expr) => {
                    self.trial::<S>(
                        $tableau,
                        rtol,
                        f,
                        span,
                        end_derivative,
                        point,
                        statistics,
                        work,
                    )
                };
            }
            let trial = match pair {
                0 => trial_of!(PAIRS[0]),
                1 => trial_of!(PAIRS[1]),
                2 => trial_of!(PAIRS[2]),
                _ => trial_of!(PAIRS[3]),
            };
            match trial {
                Some(error) if error <= 1.0 => {
                    // The new state in, the old one to `next` (no copies).
                    std::mem::swap(&mut point.x, &mut self.next);
                    // First same as last: the end derivative starts the next step.
                    if end_derivative {
                        point.derivative[..n].copy_from_slice(&work[stages * n..(stages + 1) * n]);
                    } else {
                        point.derivative_known = false;
                    }
                    point.at = s_next;
                    statistics.accepted_steps += 1;
                    let mut factor = tableau.growth(error);
                    if rejected == pair {
                        factor = factor.min(1.0);
                    }
                    let next_proposal = step * factor;
                    for &other in pairs {
                        let stale = &mut carried.next_step[other];
                        *stale = smaller(*stale * STALE_GROWTH, MAX_FACTOR * step);
                    }
                    // A step cut short to land on the limit whose error allowed more than
                    // MAX_FACTOR times it says little about the step the solution allows;
                    // keep the longer proposal. Finite, so that an FMU state can carry it (a
                    // step of 1.7e308 would propose ten times that).
                    let kept =
                        if step < proposed && factor == MAX_FACTOR && proposed > next_proposal {
                            proposed
                        } else {
                            next_proposal
                        };
                    carried.next_step[pair] = smaller(kept, f64::MAX);
                    if s_next >= target {
                        // No step is held yet (cleared above): the last one's polynomial.
                        if s_next > target {
                            self.dense::<S>(tableau, f, (at, s_next), point, statistics, held);
                        }
                        return Ok(());
                    }
                    rejected = NONE;
                    last_trial_non_finite = false;
                }
                trial => {
                    statistics.rejected_steps += 1;
                    let factor = match trial {
                        Some(error) => tableau.growth(error).max(MIN_FACTOR),
                        None => MIN_FACTOR,
                    };
                    carried.next_step[pair] = step * factor;
                    rejected = pair;
                    last_trial_non_finite = trial.is_none();
                }
            }
        }
    }

    /// One step from `point` to `s_next` into `self.next`, with the stage derivatives in
    /// rows of `work` ([`WORK_ROWS`] rows; the derivative at the end too when
    /// `end_derivative`).
    /// Returns the error norm, or `None` when the new state, its derivative or the error is
    /// not finite (checked once: a non-finite stage spreads into them).
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    #[inline(always)]
    fn trial<S: StateCount>(
        &mut self,
        tableau: &Tableau,
        rtol: f64,
        f: &mut impl Rhs,
        (at, s_next): (f64, f64),
        end_derivative: bool,
        point: &Point,
        statistics: &mut Statistics,
        work: &mut [f64],
    ) -> Option<f64> {
        let n = S::of(point.x.len());
        let x = &point.x[..n];
        let dt = s_next - at;
        let stages = tableau.b.len();
        let EmbeddedRk { nominals, next } = self;
        let (k, scratch) = work.split_at_mut(STAGE * n);
        let (stage, error3) = scratch[..2 * n].split_at_mut(n);
        let (nominals, next) = (&nominals[..n], &mut next[..n]);
        k[..n].copy_from_slice(&point.derivative[..n]);
        for i in 1..stages {
            let (done, rest) = k.split_at_mut(i * n);
            combine(stage, x, dt, tableau.a[i], done);
            f(at + tableau.c[i] * dt, stage, &mut rest[..n]);
        }
        let (done, rest) = k.split_at_mut(stages * n);
        combine(next, x, dt, tableau.b, done);
        statistics.evaluations += stages as u64 - 1;
        if !all_finite(next) {
            return None;
        }
        if end_derivative {
            statistics.evaluations += 1;
            f(s_next, next, &mut rest[..n]);
            if !all_finite(&rest[..n]) {
                return None;
            }
        }
        if n == 0 {
            return Some(0.0);
        }
        let k = &*k;
        // sc_i = atol_i + rtol max(|x_i|, |x_new_i|) with atol_i = rtol nominal_i: one
        // division per state and step, and the factor rtol applied to the sums.
        // Both states are finite here: a plain comparison is `max` (without its NaN rules).
        let scale = |i: usize| {
            let (old, new) = (x[i].abs(), next[i].abs());
            nominals[i] + if new > old { new } else { old }
        };
        let mean = |sum: f64| sum / (n as f64 * rtol * rtol);
        let error = match tableau.error {
            ErrorEstimate::Embedded(e) => {
                weighted(stage, e, k);
                let mut sum = 0.0;
                for i in 0..n {
                    sum += (stage[i] / scale(i)).powi(2);
                }
                dt.abs() * mean(sum).sqrt()
            }
            ErrorEstimate::Dop853 { e5, e3 } => {
                weighted(stage, e5, k);
                weighted(error3, e3, k);
                let (mut sum5, mut sum3) = (0.0, 0.0);
                for i in 0..n {
                    let inverse = 1.0 / scale(i);
                    sum5 += (stage[i] * inverse).powi(2);
                    sum3 += (error3[i] * inverse).powi(2);
                }
                let (e5_squared, e3_squared) = (mean(sum5), mean(sum3));
                let denominator = e5_squared + 0.01 * e3_squared;
                if denominator > 0.0 {
                    // The means carry the 1/n of Hairer's formula already.
                    dt.abs() * e5_squared / denominator.sqrt()
                } else {
                    0.0
                }
            }
        };
        error.is_finite().then_some(error)
    }

    /// The polynomial of the step just accepted from `from` to `to` (the state at its start
    /// in `self.next`, its stage derivatives in the work array) into the work array's last
    /// rows ([`Held`]). DOP853's takes three more evaluations (their derivatives in rows 13
    /// to 15, their stage in row 16), and its rows are written state by state, each over
    /// the stage derivatives of the state it is made of. A polynomial that is not finite
    /// gives way to the cubic Hermite one.
    #[inline(always)]
    fn dense<S: StateCount>(
        &mut self,
        tableau: &Tableau,
        f: &mut impl Rhs,
        (from, to): (f64, f64),
        point: &Point,
        statistics: &mut Statistics,
        held: &mut Held,
    ) {
        let n = S::of(point.x.len());
        let dt = to - from;
        let stages = tableau.b.len();
        let first = held.first();
        let (old, x) = (&self.next[..n], &point.x[..n]);
        let work = held.work();
        match tableau.dense {
            DenseOutput::Powers(p) => {
                let rows = p[0].len();
                let (k, polynomial) = work.split_at_mut(first);
                polynomial[..n].copy_from_slice(old);
                let mut column = [0.0; MAX_DENSE_WEIGHTS];
                for j in 0..rows {
                    for (i, row) in p.iter().enumerate() {
                        column[i] = dt * row[j];
                    }
                    let out = &mut polynomial[(j + 1) * n..(j + 2) * n];
                    weighted(out, &column[..p.len()], k);
                }
                held.form = Form::Powers { rows };
            }
            DenseOutput::Dop853 { c, a, d } => {
                let (rows, stage) = work.split_at_mut(DENSE_STAGE * n);
                let stage = &mut stage[..n];
                for (e, (c, a)) in c.iter().zip(a).enumerate() {
                    let (done, rest) = rows.split_at_mut((stages + 1 + e) * n);
                    combine(stage, old, dt, a, done);
                    f(from + c * dt, stage, &mut rest[..n]);
                }
                statistics.evaluations += 3;
                let mut weights = [[0.0; MAX_DENSE_WEIGHTS]; 4];
                for (scaled, d) in weights.iter_mut().zip(d) {
                    for (scaled, w) in scaled.iter_mut().zip(d.iter()) {
                        *scaled = dt * w;
                    }
                }
                for i in 0..n {
                    let mut k = [0.0; MAX_DENSE_WEIGHTS];
                    for (j, k) in k.iter_mut().enumerate() {
                        *k = work[j * n + i];
                    }
                    let (f_old, f_new) = (k[0], k[stages]);
                    let delta = x[i] - old[i];
                    let mut column = [old[i], delta, dt * f_old - delta, 0.0, 0.0, 0.0, 0.0, 0.0];
                    column[3] = 2.0 * delta - dt * (f_new + f_old);
                    for ((value, w), d) in column[4..].iter_mut().zip(&weights).zip(d) {
                        // As `weighted` sums: the first product, then the others not zero.
                        *value = w[0] * k[0];
                        for j in 1..d.len() {
                            if w[j] != 0.0 {
                                *value += w[j] * k[j];
                            }
                        }
                    }
                    for (r, value) in column.into_iter().enumerate() {
                        work[first + r * n + i] = value;
                    }
                }
                held.form = Form::Alternating;
            }
        }
        held.from = from;
        held.to = to;
        if !held.is_finite() {
            let (k, polynomial) = held.parts();
            hermite(polynomial, old, &k[..n], x, &point.derivative[..n], dt);
            held.form = Form::Powers { rows: 3 };
        }
    }

    /// A first step size for each pair from the derivatives at the start (Hairer, Nørsett,
    /// Wanner, §II.4, "Starting step size"; SciPy's `select_initial_step`): one extra
    /// evaluation for all of them.
    #[allow(clippy::too_many_arguments)]
    fn initial_step<S: StateCount>(
        &mut self,
        pairs: &[usize],
        rtol: f64,
        f: &mut impl Rhs,
        point: &Point,
        h: f64,
        carried: &mut Carried,
        statistics: &mut Statistics,
        held: &mut Held,
    ) {
        let n = S::of(point.x.len());
        let (x, f0) = (&point.x[..n], &point.derivative[..n]);
        let EmbeddedRk {
            nominals,
            next: scale,
        } = self;
        let (k, rest) = held.work().split_at_mut(STAGE * n);
        let stage = &mut rest[..n];
        for i in 0..n {
            scale[i] = rtol * (nominals[i] + x[i].abs());
        }
        let f1 = &mut k[..n];
        let d0 = scaled_rms(x.iter().copied(), scale);
        let d1 = scaled_rms(f0.iter().copied(), scale);
        // Hairer's fallback of 1e-6 s: a step in the time since the origin, which resolves
        // it at every t (at t = 1.7e9 s itself it would be 4 ulps).
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(h);
        for i in 0..n {
            stage[i] = x[i] + h0 * f0[i];
        }
        statistics.evaluations += 1;
        f(point.at + h0, stage, f1);
        let d2 = scaled_rms(f1.iter().zip(f0.iter()).map(|(a, b)| a - b), scale) / h0;
        for &pair in pairs {
            let order = PAIRS[pair].error_order as f64;
            let h1 = if d1.max(d2) <= 1e-15 {
                (h0 * 1e-3).max(1e-6)
            } else {
                (0.01 / d1.max(d2)).powf(1.0 / (order + 1.0))
            };
            // `min` ignores a NaN h1 from a non-finite trial derivative.
            carried.next_step[pair] = (100.0 * h0).min(h1).min(h);
        }
        // Choosing among pairs, the cheapest one is first tried across the whole span: the
        // heuristic's guess is cautious by design (the error control then grows the step
        // tenfold per step), and a more expensive pair chosen on it would keep it from ever
        // growing. A trial that fails costs the cheapest pair's evaluations once.
        if pairs.len() > 1 {
            carried.next_step[pairs[0]] = h;
        }
    }
}

/// The pair of `pairs` that takes the fewest evaluations at the step sizes `proposals`: to
/// reach the limit `remaining` ahead when `landing` (a whole number of steps each), else per
/// unit of time (its polynomial's evaluations included). The cheaper pair wins a tie.
/// `pairs` are in the order of [`PAIRS`], fewest evaluations per step first, so when landing
/// the first pair that reaches the limit in one step ends the search: none after it is
/// cheaper (in a closed loop the first pair does, and nothing is divided or rounded).
#[inline]
fn choose(pairs: &[usize], proposals: &[f64; PAIR_COUNT], remaining: f64, landing: bool) -> usize {
    let first = pairs[0];
    if pairs.len() == 1 || landing && reach(true) * proposals[first] >= remaining {
        return first;
    }
    let mut best = (pairs[0], f64::INFINITY);
    for &pair in pairs {
        let tableau = PAIRS[pair];
        let step = proposals[pair];
        let cost = if landing {
            let reaches = reach(true) * step >= remaining;
            let steps = if reaches {
                1.0
            } else {
                (remaining / (reach(true) * step)).ceil()
            };
            let cost = tableau.evaluations(steps);
            if reaches {
                return if cost < best.1 { pair } else { best.0 };
            }
            cost
        } else {
            let dense = match tableau.dense {
                DenseOutput::Dop853 { .. } => 3.0,
                DenseOutput::Powers(_) => 0.0,
            };
            (tableau.b.len() as f64 + dense) / step.min(remaining)
        };
        if cost < best.1 {
            best = (pair, cost);
        }
    }
    best.0
}

/// The cube root of `x` (finite, above `GROWTH_BOUND[3]`) to about 2e-14 relative, for a
/// step size (which needs a few digits): a first guess from the bits (a third of the
/// exponent), refined by two Halley iterations (cubic convergence: 3e-2, 2e-5, 2e-14). A
/// third of libm's correctly rounded `cbrt`'s instructions, which the pendulum's closed loop
/// takes on nearly every step (the 3rd-order pairs; the manipulator's and quadrotor's after
/// about 2 s take none). Above 1e300, where `x + 2 y^3` would overflow, `cbrt` itself.
#[inline(always)]
fn cube_root(x: f64) -> f64 {
    if x > 1e300 {
        return x.cbrt();
    }
    let mut y = f64::from_bits(x.to_bits() / 3 + 0x2a9f_7893_782d_a1ce);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y
}

/// The smaller of `a` and `b`, neither NaN (a comparison, without `f64::min`'s NaN rules): the
/// step sizes are never NaN.
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// How much longer than proposed a step that lands on the limit may be: when landing on
/// the target, up to where the error is predicted to reach the tolerance itself (the
/// proposal carries the safety factor): one step more costs more than the risk of a
/// rejection. Else 1%, rather than leaving a sliver (as `dopri5.f` does).
fn reach(landing: bool) -> f64 {
    if landing {
        1.0 / SAFETY
    } else {
        1.01
    }
}

/// The RMS norm of `values / scale`.
fn scaled_rms(values: impl Iterator<Item = f64>, scale: &[f64]) -> f64 {
    let sum: f64 = values.zip(scale).map(|(v, s)| (v / s).powi(2)).sum();
    (sum / scale.len() as f64).sqrt()
}

/// `out = sum_j weights_j k_j` over the first `weights.len()` (> 0) rows of `k`: one pass
/// over `out` per weight, the zero ones skipped after the first. Row 0, the derivative at
/// the start of the step, is always finite, so its product is one even for a zero weight.
/// Plain index loops over rows of exactly `out.len()`: a few states, no iterator set-up.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn weighted(out: &mut [f64], weights: &[f64], k: &[f64]) {
    let n = out.len();
    let row = &k[..n];
    for i in 0..n {
        out[i] = weights[0] * row[i];
    }
    for (j, &w) in weights.iter().enumerate().skip(1) {
        if w != 0.0 {
            let row = &k[j * n..j * n + n];
            for i in 0..n {
                out[i] += w * row[i];
            }
        }
    }
}

/// `out = x + dt * sum_j weights_j k_j` over the first `weights.len()` rows of `k`.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn combine(out: &mut [f64], x: &[f64], dt: f64, weights: &[f64], k: &[f64]) {
    weighted(out, weights, k);
    let x = &x[..out.len()];
    for i in 0..out.len() {
        out[i] = x[i] + dt * out[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cube_root_is_libms_to_the_digits_a_step_size_needs_at_every_magnitude() {
        let mut x = GROWTH_BOUND[3];
        while x < f64::MAX / 1.37 {
            let (fast, exact) = (cube_root(x), x.cbrt());
            assert!(
                (fast / exact - 1.0).abs() < 5e-14,
                "{x:e}: {fast} vs {exact}"
            );
            x *= 1.37;
        }
        for x in [1.0, 8.0, 1e300, 1.0000001e300, f64::MAX] {
            assert!((cube_root(x) / x.cbrt() - 1.0).abs() < 5e-14, "{x:e}");
        }
    }
}

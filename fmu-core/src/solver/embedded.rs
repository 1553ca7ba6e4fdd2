//! Explicit embedded Runge–Kutta pairs with step-size control (Hairer, Nørsett, Wanner,
//! *Solving ODEs I*, §II.4): one engine for Dormand–Prince 5(4) and DOP853, which differ
//! only in their [`Tableau`].
//!
//! - First same as last: the derivative at the end of an accepted step is the first stage of
//!   the next.
//! - The error of a step is measured in the RMS norm of `err_i / sc_i` with
//!   `sc_i = rtol * (nominal_i + max(|x_i|, |x_new_i|))` and accepted when at most 1.
//! - The next step is `h * clamp(0.9 * err^(-1/(q+1)), 0.2, 10)`, not larger after a
//!   rejection within the same step (the controller of SciPy's `solve_ivp`).
//! - The last step lands exactly on the end time; a step up to 1% longer than proposed is
//!   taken rather than leaving a sliver (as `dopri5.f` does).
//! - Steps are measured in the time since the start of the call, so that they do not depend
//!   on the magnitude of t: a run from t0 = 1.7e9 s takes the steps of a run from 0.

use super::{all_finite, Carried, Rhs, SolverFailure, Statistics, MAX_INTERNAL_STEPS};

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
}

/// How a pair estimates the local error from its `s + 1` stage derivatives (the last one is
/// the derivative at the end of the step).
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

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// The most stages of any tableau here (DOP853).
const MAX_STAGES: usize = 12;

/// Work arrays of the embedded pairs.
pub struct EmbeddedRk {
    nominals: Vec<f64>,
    /// `MAX_STAGES + 1` rows of stage derivatives; row 0 is the derivative at the start of
    /// the current step.
    k: Vec<f64>,
    stage: Vec<f64>,
    next: Vec<f64>,
}

/// The RMS norm of `values / scale`.
fn scaled_rms(values: impl Iterator<Item = f64>, scale: &[f64]) -> f64 {
    let sum: f64 = values.zip(scale).map(|(v, s)| (v / s).powi(2)).sum();
    (sum / scale.len() as f64).sqrt()
}

impl EmbeddedRk {
    pub fn new(nominals: &[f64]) -> EmbeddedRk {
        let n = nominals.len();
        EmbeddedRk {
            nominals: nominals.to_vec(),
            k: vec![0.0; (MAX_STAGES + 1) * n],
            stage: vec![0.0; n],
            next: vec![0.0; n],
        }
    }

    /// Integrates `x` from `t0` to exactly `t0 + h`. `derivative` is f(t0, x) on entry and
    /// f at the point reached on return; on failure that point is the last accepted one.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate(
        &mut self,
        tableau: &Tableau,
        rtol: f64,
        f: &mut impl Rhs,
        t0: f64,
        h: f64,
        x: &mut [f64],
        derivative: &mut [f64],
        carried: &mut Carried,
        statistics: &mut Statistics,
    ) -> Result<(), SolverFailure> {
        let n = x.len();
        self.k[..n].copy_from_slice(derivative);
        // Steps are taken in the time since t0, `s`, from 0 to the span the host's time
        // really advances by, so that they are the same at t0 = 1.7e9 s as at 0 (at t, a
        // step would resolve only to the spacing of f64 there, 2.4e-7 s at 1.7e9 s).
        let span = (t0 + h) - t0;
        let mut proposed = if carried.next_step > 0.0 {
            carried.next_step
        } else {
            self.initial_step(tableau, rtol, f, t0, span, x, statistics)
        };
        let exponent = -1.0 / (tableau.error_order as f64 + 1.0);
        let stages = tableau.b.len();
        let mut s = 0.0;
        let mut attempts = 0u64;
        let mut rejected = false;
        let mut last_trial_non_finite = false;
        let result = loop {
            let t = t0 + s;
            let remaining = span - s;
            let last = proposed * 1.01 >= remaining;
            let step = if last { remaining } else { proposed };
            // A step shortened to land on the end may be tiny; one cut down by the error
            // control may not be smaller than time since t0 can resolve (Hairer's dopri5.f:
            // 0.1 |h| <= |x| uround).
            if !last && step < 16.0 * f64::EPSILON * s.max(span) {
                break Err(if last_trial_non_finite {
                    SolverFailure::NonFinite { time: t }
                } else {
                    SolverFailure::StepSizeUnderflow { time: t, step }
                });
            }
            attempts += 1;
            if attempts > MAX_INTERNAL_STEPS {
                break Err(SolverFailure::TooManySteps { time: t });
            }
            let s_next = if last { span } else { s + step };
            // The end of the last step is the host's t0 + h exactly.
            let t_next = if last { t0 + h } else { t0 + s_next };
            match self.trial(tableau, rtol, f, (t, t_next), s_next - s, x, statistics) {
                Some(error) if error <= 1.0 => {
                    x.copy_from_slice(&self.next);
                    // First same as last: the end derivative starts the next step.
                    let (start, rest) = self.k.split_at_mut(stages * n);
                    start[..n].copy_from_slice(&rest[..n]);
                    statistics.accepted_steps += 1;
                    let mut factor = if error == 0.0 {
                        MAX_FACTOR
                    } else {
                        (SAFETY * error.powf(exponent)).min(MAX_FACTOR)
                    };
                    if rejected {
                        factor = factor.min(1.0);
                    }
                    let next_proposal = step * factor;
                    if last {
                        // A step cut short to land on t_end says little about the step the
                        // solution allows; keep the longer proposal for the next call.
                        // Finite, so that an FMU state can carry it (a step of 1.7e308
                        // would propose ten times that).
                        carried.next_step = if step < proposed {
                            next_proposal.max(proposed)
                        } else {
                            next_proposal
                        }
                        .min(f64::MAX);
                        break Ok(());
                    }
                    s = s_next;
                    proposed = next_proposal;
                    rejected = false;
                    last_trial_non_finite = false;
                }
                trial => {
                    statistics.rejected_steps += 1;
                    let factor = match trial {
                        Some(error) => (SAFETY * error.powf(exponent)).max(MIN_FACTOR),
                        None => MIN_FACTOR,
                    };
                    proposed = step * factor;
                    rejected = true;
                    last_trial_non_finite = trial.is_none();
                }
            }
        };
        derivative.copy_from_slice(&self.k[..n]);
        result
    }

    /// One step from `(t, x)` by `dt`, ending at time `t_next`, into `self.next`, with the
    /// stage derivatives in `self.k` (row 0 given). Returns the error norm, or `None` when a
    /// stage or the new state is not finite.
    #[allow(clippy::too_many_arguments)]
    fn trial(
        &mut self,
        tableau: &Tableau,
        rtol: f64,
        f: &mut impl Rhs,
        (t, t_next): (f64, f64),
        dt: f64,
        x: &[f64],
        statistics: &mut Statistics,
    ) -> Option<f64> {
        let n = x.len();
        let stages = tableau.b.len();
        let EmbeddedRk {
            nominals,
            k,
            stage,
            next,
            ..
        } = self;
        for i in 1..stages {
            let (done, rest) = k.split_at_mut(i * n);
            combine(stage, x, dt, tableau.a[i], done);
            statistics.evaluations += 1;
            f(t + tableau.c[i] * dt, stage, &mut rest[..n]);
            if !all_finite(&rest[..n]) {
                return None;
            }
        }
        let (done, rest) = k.split_at_mut(stages * n);
        combine(next, x, dt, tableau.b, done);
        if !all_finite(next) {
            return None;
        }
        statistics.evaluations += 1;
        f(t_next, next, &mut rest[..n]);
        if !all_finite(&rest[..n]) {
            return None;
        }
        // sc_i = atol_i + rtol max(|x_i|, |x_new_i|) with atol_i = rtol nominal_i.
        for i in 0..n {
            stage[i] = rtol * (nominals[i] + x[i].abs().max(next[i].abs()));
        }
        let scale = &stage[..];
        let weighted = |weights: &'static [f64], i: usize| -> f64 {
            weights
                .iter()
                .enumerate()
                .filter(|(_, w)| **w != 0.0)
                .map(|(j, w)| w * k[j * n + i])
                .sum()
        };
        if n == 0 {
            return Some(0.0);
        }
        let error = match tableau.error {
            ErrorEstimate::Embedded(e) => scaled_rms((0..n).map(|i| dt * weighted(e, i)), scale),
            ErrorEstimate::Dop853 { e5, e3 } => {
                let e5_squared = scaled_rms((0..n).map(|i| weighted(e5, i)), scale).powi(2);
                let e3_squared = scaled_rms((0..n).map(|i| weighted(e3, i)), scale).powi(2);
                let denominator = e5_squared + 0.01 * e3_squared;
                if denominator > 0.0 {
                    // The RMS norms carry the 1/n of Hairer's formula already.
                    dt.abs() * e5_squared / denominator.sqrt()
                } else {
                    0.0
                }
            }
        };
        Some(error)
    }

    /// A first step size from the derivatives at the start (Hairer, Nørsett, Wanner, §II.4,
    /// "Starting step size"; SciPy's `select_initial_step`): one extra evaluation.
    #[allow(clippy::too_many_arguments)]
    fn initial_step(
        &mut self,
        tableau: &Tableau,
        rtol: f64,
        f: &mut impl Rhs,
        t0: f64,
        h: f64,
        x: &[f64],
        statistics: &mut Statistics,
    ) -> f64 {
        let n = x.len();
        if n == 0 {
            return h;
        }
        let EmbeddedRk {
            nominals,
            k,
            stage,
            next: scale,
            ..
        } = self;
        for i in 0..n {
            scale[i] = rtol * (nominals[i] + x[i].abs());
        }
        let (f0, rest) = k.split_at_mut(n);
        let f1 = &mut rest[..n];
        let d0 = scaled_rms(x.iter().copied(), scale);
        let d1 = scaled_rms(f0.iter().copied(), scale);
        // Hairer's fallback of 1e-6 s: a step in the time since t0, which resolves it at
        // every t0 (at t = 1.7e9 s itself it would be 4 ulps).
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
        f(t0 + h0, stage, f1);
        let d2 = scaled_rms(f1.iter().zip(f0.iter()).map(|(a, b)| a - b), scale) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / (tableau.error_order as f64 + 1.0))
        };
        // `min` ignores a NaN h1 from a non-finite trial derivative.
        (100.0 * h0).min(h1).min(h)
    }
}

/// `out = x + dt * sum_j weights_j k_j` over the first `weights.len()` rows of `k`.
fn combine(out: &mut [f64], x: &[f64], dt: f64, weights: &[f64], k: &[f64]) {
    let n = x.len();
    out.fill(0.0);
    for (j, &w) in weights.iter().enumerate() {
        if w != 0.0 {
            for (o, kj) in out.iter_mut().zip(&k[j * n..(j + 1) * n]) {
                *o += w * kj;
            }
        }
    }
    for (o, xi) in out.iter_mut().zip(x) {
        *o = xi + dt * *o;
    }
}

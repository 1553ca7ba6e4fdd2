//! The integrators inside `fmi2DoStep`: Ralston 3(2), Bogacki–Shampine 3(2), Dormand–Prince
//! 5(4) and DOP853 with error control and dense output, alone or chosen per step (`auto`),
//! and classical fixed-step Runge–Kutta 4.
//!
//! An [`Integrator`] owns every work array, sized once when an instance is created, so that a
//! step allocates nothing. An error-controlled step may end past the communication point the
//! host asked for; the points inside it are then answered from the step's polynomial
//! ([`dense`]), and the next `fmi2DoStep` continues from the step's end, until a value the
//! derivatives depend on changes ([`Integrator::restart`]). What determines its future (the
//! proposed step size, its point, the held step) are fields of an FMU state
//! ([`Integrator::fields`]).
//!
//! Tolerances: the relative tolerance `rtol` is the experiment's; the absolute tolerance of
//! state `i` is `rtol * nominal_i`, so a state is accurate to `rtol * (nominal_i + |x_i|)`
//! per step.

mod bs3;
mod dense;
mod dop853;
mod dopri5;
mod embedded;
mod rk4;
pub mod settings;

pub use settings::{Method, SolverSettings};

use crate::fmu_state::Fields;
use dense::Held;
use embedded::EmbeddedRk;
use rk4::Rk4;

/// Internal steps (accepted and rejected) one `fmi2DoStep` may take before it gives up, as
/// Hairer's `nmax`: a bound on the work a host's single call can trigger.
pub const MAX_INTERNAL_STEPS: u64 = 100_000;

/// The smallest relative tolerance honoured (as SciPy's `solve_ivp`): below it, round-off
/// in the step's arithmetic exceeds the error being controlled.
pub const MIN_RELATIVE_TOLERANCE: f64 = 100.0 * f64::EPSILON;

/// Why an integration stopped before reaching its end time. The state passed in is left at
/// the last point that was fully computed and accepted, and `time` says where that is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverFailure {
    /// A state or derivative became NaN or infinite, and no smaller step avoided it.
    NonFinite { time: f64 },
    /// The error control asked for a step too small to advance time in f64.
    StepSizeUnderflow { time: f64, step: f64 },
    /// More than [`MAX_INTERNAL_STEPS`] internal steps would be needed.
    TooManySteps { time: f64 },
}

impl SolverFailure {
    /// The time of the last accepted point.
    pub fn time(self) -> f64 {
        match self {
            SolverFailure::NonFinite { time }
            | SolverFailure::StepSizeUnderflow { time, .. }
            | SolverFailure::TooManySteps { time } => time,
        }
    }
}

impl SolverFailure {
    /// The same failure with its time `origin` later (offsets to absolute times).
    pub fn shifted(self, origin: f64) -> SolverFailure {
        match self {
            SolverFailure::NonFinite { time } => SolverFailure::NonFinite {
                time: origin + time,
            },
            SolverFailure::StepSizeUnderflow { time, step } => SolverFailure::StepSizeUnderflow {
                time: origin + time,
                step,
            },
            SolverFailure::TooManySteps { time } => SolverFailure::TooManySteps {
                time: origin + time,
            },
        }
    }
}

impl std::fmt::Display for SolverFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            SolverFailure::NonFinite { time } => write!(
                f,
                "the state or its derivative became non-finite after t = {time} s"
            ),
            SolverFailure::StepSizeUnderflow { time, step } => write!(
                f,
                "the error control needed a step of {step:e} s at t = {time} s, too small to advance time"
            ),
            SolverFailure::TooManySteps { time } => write!(
                f,
                "more than {MAX_INTERNAL_STEPS} internal steps were needed; stopped at t = {time} s"
            ),
        }
    }
}

/// Work counters since instantiation (or the last reset).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Statistics {
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Internal steps taken.
    pub accepted_steps: u64,
    /// Internal steps refused by the error control (or for a non-finite trial) and retried.
    pub rejected_steps: u64,
}

/// What the integrator carries from one `fmi2DoStep` to the next besides its point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Carried {
    /// The step size the error control proposes for the next internal step of each pair
    /// (Ralston, Bogacki–Shampine, Dormand–Prince, DOP853) [s]; 0 when none was taken yet
    /// (the first step then chooses one from the derivatives).
    pub next_step: [f64; PAIR_COUNT],
}

/// The embedded pairs `auto` chooses from (Ralston 3(2), Bogacki–Shampine 3(2), Dormand–Prince
/// 5(4), DOP853).
pub const PAIR_COUNT: usize = 4;

/// See [`Integrator::before_step`].
#[derive(Clone, Copy, Debug)]
pub struct BeforeStep {
    carried: Carried,
    restarted: bool,
}

/// How many states the integrator works on: fixed when the library is compiled (a model's
/// declaration), so that its kernels are loops of a known length which the compiler unrolls
/// and keeps in registers, or the length of the arrays it is given ([`AnyCount`]).
pub trait StateCount {
    /// The count, when it is fixed.
    const FIXED: Option<usize>;

    /// The count for arrays of length `len` (the fixed one, a constant, when there is one).
    #[inline(always)]
    fn of(len: usize) -> usize {
        match Self::FIXED {
            Some(n) => n,
            None => len,
        }
    }
}

/// States counted at run time: the arrays' length.
pub struct AnyCount;

impl StateCount for AnyCount {
    const FIXED: Option<usize> = None;
}

/// The right-hand side `dx/dt = f(s, x)`, written into its last argument; `s` is the time as
/// an offset from the origin the caller chose.
pub trait Rhs: FnMut(f64, &[f64], &mut [f64]) {}
impl<F: FnMut(f64, &[f64], &mut [f64])> Rhs for F {}

/// Where the integration is: the time `at` (an offset from the origin), the state there and,
/// when known, its derivative.
pub struct Point {
    pub at: f64,
    pub x: Vec<f64>,
    pub derivative: Vec<f64>,
    pub derivative_known: bool,
}

/// One instance's integrator: the work arrays of its methods (RK4 borrows rows of the
/// embedded pairs'), its point, the step it holds and the work counters.
///
/// The integrator's point may lie ahead of the caller's time: an error-controlled step may
/// end past a communication point, and the points inside it are answered from the step's
/// polynomial ([`dense`]) while nothing the derivatives depend on changes. Whatever changes
/// (a value set, an FMU state restored, a reset) calls [`Integrator::restart`]: the next
/// step starts afresh exactly where the caller is. Each point is evaluated at most once
/// (first same as last). A point reached by a landing Ralston step is accepted before its
/// derivative is known (`derivative_known` false); the next step evaluates it first and
/// fails there, without moving, when it is not finite, so no step starts from one.
pub struct Integrator {
    embedded: EmbeddedRk,
    carried: Carried,
    statistics: Statistics,
    /// Whether `point` (and `held`) continue the caller's trajectory.
    live: bool,
    /// Whether the last step started afresh (see [`Integrator::lands`]).
    restarted: bool,
    pub(crate) point: Point,
    held: Held,
    /// Where the last [`Integrator::integrate`] ended.
    landed: Option<f64>,
}

impl Integrator {
    /// An integrator for states with these nominal values (a model's table, not copied).
    pub fn new(nominals: &'static [f64]) -> Integrator {
        let n = nominals.len();
        Integrator {
            embedded: EmbeddedRk::new(nominals),
            carried: Carried::default(),
            statistics: Statistics::default(),
            live: false,
            restarted: false,
            point: Point {
                at: 0.0,
                x: vec![0.0; n],
                derivative: vec![0.0; n],
                derivative_known: false,
            },
            held: Held::new(n, embedded::WORK_ROWS),
            landed: None,
        }
    }

    /// Advances the caller's state `x` at time `now` to `target` (times are offsets from an
    /// origin of the caller's), stepping never past `limit` (>= `target`; equal to it to land
    /// every step on the target). The first step continues the integrator's point and held
    /// step when they are the caller's; otherwise, or after [`Integrator::restart`], it starts
    /// from `(now, x)`. On failure `x` holds the last accepted point, where the failure's time
    /// is. `S` counts the states.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn advance<S: StateCount>(
        &mut self,
        settings: SolverSettings,
        rtol: f64,
        f: &mut impl Rhs,
        x: &mut [f64],
        now: f64,
        (target, limit): (f64, f64),
    ) -> Result<(), SolverFailure> {
        let n = S::of(x.len());
        if n == 0 {
            // Without states there is nothing to integrate.
            return Ok(());
        }
        let x = &mut x[..n];
        let Integrator {
            point, held, live, ..
        } = self;
        let answered = |s: f64| s == point.at || held.covers(s);
        if !(*live && answered(now) && (target >= point.at || held.covers(target))) {
            point.at = now;
            point.x[..n].copy_from_slice(x);
            point.derivative_known = false;
            held.clear();
            *live = true;
        }
        if target > point.at {
            if let Err(failure) = self.step_to::<S>(settings, rtol, f, (target, limit)) {
                x.copy_from_slice(&self.point.x[..n]);
                return Err(failure);
            }
        }
        if target == self.point.at {
            x.copy_from_slice(&self.point.x[..n]);
        } else {
            self.held.evaluate::<S>(target, x);
        }
        Ok(())
    }

    /// Steps the point on to `target` or past it, never past `limit`.
    #[inline(always)]
    fn step_to<S: StateCount>(
        &mut self,
        settings: SolverSettings,
        rtol: f64,
        f: &mut impl Rhs,
        (target, limit): (f64, f64),
    ) -> Result<(), SolverFailure> {
        let point = &mut self.point;
        let statistics = &mut self.statistics;
        let n = S::of(point.x.len());
        if !point.derivative_known {
            statistics.evaluations += 1;
            let derivative = &mut point.derivative[..n];
            f(point.at, &point.x[..n], derivative);
            if !all_finite(derivative) {
                // Not kept: an FMU state carries only finite values.
                point.derivative.fill(0.0);
                return Err(SolverFailure::NonFinite { time: point.at });
            }
            point.derivative_known = true;
        }
        let pairs: &[usize] = match settings.method {
            Method::Rk4 => {
                self.held.clear();
                let (from, fixed_step) = (point.at, settings.fixed_step);
                let (x, derivative) = (&mut point.x, &mut point.derivative);
                let work = &mut self.held.work()[..Rk4::ROWS * x.len()];
                let result = Rk4::in_rows(work, x.len()).integrate(
                    f,
                    from,
                    target - from,
                    fixed_step,
                    x,
                    derivative,
                    statistics,
                );
                point.at = result.map_or_else(|failure| failure.time(), |()| target);
                return result;
            }
            Method::Dopri5 => &[2],
            Method::Dop853 => &[3],
            Method::Auto => &[0, 1, 2, 3],
        };
        let (carried, held) = (&mut self.carried, &mut self.held);
        self.embedded.advance::<S>(
            pairs,
            rtol,
            f,
            point,
            (target, limit),
            carried,
            statistics,
            held,
        )
    }

    /// Integrates `x` from the absolute time `t0` to exactly `t0 + h`, every step measured
    /// from `t0` and `f` given absolute times; a call from where the last one ended continues
    /// it (its derivative, its step size). A convenience over [`Integrator::advance`].
    #[allow(clippy::too_many_arguments)]
    pub fn integrate(
        &mut self,
        settings: SolverSettings,
        rtol: f64,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]),
        t0: f64,
        h: f64,
        x: &mut [f64],
    ) -> Result<(), SolverFailure> {
        // The next communication point may differ from where the last call ended by
        // rounding (k h against (k - 1) h + h): the same point.
        let same = self
            .landed
            .is_some_and(|t| (t - t0).abs() <= 4.0 * f64::EPSILON * t.abs().max(t0.abs()))
            && self.live
            && self.point.x == x;
        if same {
            self.point.at = 0.0;
            self.held.clear();
        } else {
            self.restart();
        }
        let span = (t0 + h) - t0;
        let mut g = |s: f64, x: &[f64], dx: &mut [f64]| {
            // The end of the last step is t0 + h exactly.
            f(if s == span { t0 + h } else { t0 + s }, x, dx)
        };
        let result = self.advance::<AnyCount>(settings, rtol, &mut g, x, 0.0, (span, span));
        self.landed = Some(result.map_or_else(|failure| t0 + failure.time(), |()| t0 + h));
        result.map_err(|failure| failure.shifted(t0))
    }

    /// Whether the integrator's point is where the caller is, at `s`: the caller's state is
    /// then the point's, which is finite (the caller's states are, and no step accepts a
    /// state that is not), unlike one answered from a held step's polynomial.
    pub fn is_at(&self, s: f64) -> bool {
        self.live && self.point.at == s
    }

    /// The derivative at the integrator's point when that is where the caller is, at `s`.
    pub fn derivative_at(&self, s: f64) -> Option<&[f64]> {
        (self.is_at(s) && self.point.derivative_known).then_some(&self.point.derivative[..])
    }

    /// The derivative at the integrator's point, while it continues the caller's trajectory.
    pub fn derivative(&self) -> Option<&[f64]> {
        (self.live && self.point.derivative_known).then_some(&self.point.derivative[..])
    }

    pub fn carried(&self) -> Carried {
        self.carried
    }

    /// Whether the next step should land on its communication point rather than step past
    /// it, to be asked once per step: when it starts afresh (a value was set) and so did the
    /// last one, the host is likely to set new values at the next point too (a closed loop),
    /// where a step past it would be wasted. Remembers whether this step starts afresh.
    pub fn lands(&mut self) -> bool {
        let restart = !self.live;
        let lands = restart && self.restarted;
        self.restarted = restart;
        lands
    }

    /// Everything that determines the integrator's future, as fields of an FMU state: the
    /// proposed step size, the point, the held step and its polynomial.
    pub fn fields(&mut self, f: &mut impl Fields) {
        f.reals("integrator step sizes", &mut self.carried.next_step);
        f.flag("integrator continues", &mut self.live);
        f.flag("integrator restarted", &mut self.restarted);
        f.real("integrator time", &mut self.point.at);
        f.reals("integrator state", &mut self.point.x);
        f.flag(
            "integrator derivative known",
            &mut self.point.derivative_known,
        );
        f.reals("integrator derivative", &mut self.point.derivative);
        self.held.fields(f);
    }

    /// What undoing the next step goes back to ([`Integrator::undo_step`]).
    pub fn before_step(&self) -> BeforeStep {
        BeforeStep {
            carried: self.carried,
            restarted: self.restarted,
        }
    }

    /// Undoes the steps since `before` (from [`Integrator::before_step`]) but for the work
    /// counters: the step sizes proposed then (a failed step shrinks them to nothing) and
    /// whether the step before started afresh ([`Integrator::lands`]); the next step starts
    /// afresh where the caller is.
    pub fn undo_step(&mut self, before: BeforeStep) {
        self.restore(before.carried);
        self.restarted = before.restarted;
    }

    /// Restores a carried step size; the next step starts afresh.
    pub fn restore(&mut self, carried: Carried) {
        self.carried = carried;
        self.restart();
    }

    /// The next step starts afresh where the caller is, to be called whenever a value the
    /// derivatives depend on (an input, a parameter, a state) changes.
    pub fn restart(&mut self) {
        self.live = false;
        self.held.clear();
        self.landed = None;
    }

    pub fn statistics(&self) -> Statistics {
        self.statistics
    }

    /// Back to the state right after instantiation.
    pub fn reset(&mut self) {
        self.restore(Carried::default());
        self.restarted = false;
        self.statistics = Statistics::default();
    }
}

/// `out = x + a * k`.
fn axpy(out: &mut [f64], x: &[f64], a: f64, k: &[f64]) {
    for ((o, xi), ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + a * ki;
    }
}

/// Whether every value is finite: `v * 0` is NaN exactly for an infinite or NaN `v`, and a
/// sum with a NaN is NaN (one pass without a branch per value).
#[inline(always)]
pub(crate) fn all_finite(values: &[f64]) -> bool {
    // Two sums, of the even and the odd values: one SIMD lane each.
    let mut pairs = values.chunks_exact(2);
    let mut sums = [0.0; 2];
    for pair in &mut pairs {
        sums[0] += pair[0] * 0.0;
        sums[1] += pair[1] * 0.0;
    }
    let rest: f64 = pairs.remainder().iter().map(|v| v * 0.0).sum();
    !(sums[0] + sums[1] + rest).is_nan()
}

#[cfg(test)]
mod tests;

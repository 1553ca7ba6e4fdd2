//! Classical Runge–Kutta 4 at a fixed internal step (Hairer, Nørsett, Wanner, *Solving
//! Ordinary Differential Equations I*, §II.1, Table 1.2 "the" Runge–Kutta method).

use super::{all_finite, axpy, Rhs, SolverFailure, Statistics, MAX_INTERNAL_STEPS};

/// Classical RK4's work arrays: `ROWS` rows of the state's length in a work array the
/// integrator lends it (rows of the embedded pairs' stage derivatives, which no RK4 step
/// needs), so that an instance holds no arrays for a method it may never use.
pub struct Rk4<'a> {
    k2: &'a mut [f64],
    k3: &'a mut [f64],
    k4: &'a mut [f64],
    stage: &'a mut [f64],
    next: &'a mut [f64],
    end: &'a mut [f64],
}

impl<'a> Rk4<'a> {
    /// Rows of the work array RK4 takes.
    pub const ROWS: usize = 6;

    /// RK4 for `dimension` states in `work` (at least [`Rk4::ROWS`] rows of `dimension`).
    pub fn in_rows(work: &'a mut [f64], dimension: usize) -> Rk4<'a> {
        let (k2, rest) = work.split_at_mut(dimension);
        let (k3, rest) = rest.split_at_mut(dimension);
        let (k4, rest) = rest.split_at_mut(dimension);
        let (stage, rest) = rest.split_at_mut(dimension);
        let (next, rest) = rest.split_at_mut(dimension);
        Rk4 {
            k2,
            k3,
            k4,
            stage,
            next,
            end: &mut rest[..dimension],
        }
    }

    /// Integrates `dx/dt = f(t, x)` from `t0` to `t0 + h` in equal internal steps no larger
    /// than `max_step` (up to rounding), so that the last one lands exactly on `t0 + h`. `derivative` is
    /// f(t0, x) on entry and f at the point reached on return. A request of more than
    /// [`MAX_INTERNAL_STEPS`] steps is refused before any is taken.
    #[allow(clippy::too_many_arguments)]
    pub fn integrate(
        &mut self,
        f: &mut impl Rhs,
        t0: f64,
        h: f64,
        max_step: f64,
        x: &mut [f64],
        derivative: &mut [f64],
        statistics: &mut Statistics,
    ) -> Result<(), SolverFailure> {
        // The span the host's time really advances by (at t0 = 1.7e9 s, h = 0.01 s rounds
        // to a multiple of 2.4e-7 s): the state moves by the time the instance reports.
        let span = (t0 + h) - t0;
        // A span within the rounding of t of a whole number of `max_step` takes that many
        // steps (0.1 s from t0 = 0.3 s spans 0.10000000000000003 s, and steps of 0.01 s
        // should stay 10, not flicker to 11 with the rounding of t).
        let rounding = 8.0 * f64::EPSILON * t0.abs().max((t0 + h).abs());
        let steps = ((span - rounding) / max_step).ceil().max(1.0);
        if steps > MAX_INTERNAL_STEPS as f64 {
            return Err(SolverFailure::TooManySteps { time: t0 });
        }
        let steps = steps as u64;
        let dt = span / steps as f64;
        let Rk4 {
            k2,
            k3,
            k4,
            stage,
            next,
            end,
        } = self;
        for i in 0..steps {
            let t = t0 + i as f64 * dt;
            let t_next = if i + 1 == steps { t0 + h } else { t + dt };
            let k1 = &*derivative;
            axpy(stage, x, 0.5 * dt, k1);
            f(t + 0.5 * dt, stage, k2);
            axpy(stage, x, 0.5 * dt, k2);
            f(t + 0.5 * dt, stage, k3);
            axpy(stage, x, dt, k3);
            f(t_next, stage, k4);
            for j in 0..x.len() {
                next[j] = x[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            statistics.evaluations += 3;
            // A non-finite stage makes `next` non-finite too, so one check covers both.
            if !all_finite(next) {
                return Err(SolverFailure::NonFinite { time: t });
            }
            // The derivative at the new point is the first stage of the next step.
            statistics.evaluations += 1;
            f(t_next, next, end);
            if !all_finite(end) {
                return Err(SolverFailure::NonFinite { time: t });
            }
            x.copy_from_slice(next);
            derivative.copy_from_slice(end);
            statistics.accepted_steps += 1;
        }
        Ok(())
    }
}

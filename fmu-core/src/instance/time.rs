//! The rules of time in `fmi2DoStep`: a communication point is the instance's time up to
//! the rounding of a host's own time arithmetic, and no more, at every magnitude of t.
//!
//! What a host's arithmetic can contribute, with `u = f64::EPSILON * scale` the relative
//! rounding of f64 at the magnitudes involved:
//! - A host that accumulates `t += h` passes exactly the `point + h` the instance computed
//!   after the last step (IEEE 754 rounds both the same way): a difference of 0.
//! - A host that computes `t0 + n h` (fmpy), or converts integer nanoseconds (libcosim),
//!   differs from `fl(fl(t0 + (n - 1) h) + h)` by at most 3.5 `u`, where `scale` is the
//!   largest of `|t|`, the point, `|t0|` and `h` (the operands of the host's sums).
//! - Against a defined stop time, an accumulating host may have drifted by up to half a
//!   rounding per step taken: `N/2 + 1` `u` after `N = (stop - start) / h` steps.
//!
//! So a point more than [`POINT_ROUNDINGS`] `u` away from the instance's time is a skipped
//! or repeated interval, never rounding (the tolerance it replaces, a billionth of t, is
//! about 4000 ulps, 100 steps of 0.01 s at t = 1.7e9 s).

use super::{FmiError, FmiResult};

/// Roundings (`f64::EPSILON * scale`) a communication point may differ from the instance's
/// time: the 3.5 of a host computing `t0 + n h`, with margin.
pub const POINT_ROUNDINGS: f64 = 8.0;

/// The relative rounding of f64 at the magnitude of `scale` (between one and two ulps).
pub fn rounding(scale: f64) -> f64 {
    f64::EPSILON * scale.abs()
}

/// Checks a step request of `fmi2DoStep` from `point` by `h` against the instance's `time`,
/// its experiment's start and optional stop time. Returns the end of the step, `point + h`.
#[inline]
pub fn check_step(time: f64, start: f64, stop: Option<f64>, point: f64, h: f64) -> FmiResult<f64> {
    // The usual request, which every check of `check_step_fully` accepts: from the FMU's
    // time (within less rounding than they allow), by a positive step that advances time
    // and ends before any stop time.
    let end = point + h;
    let close = (point - time).abs() <= POINT_ROUNDINGS * rounding(time.abs().max(h));
    if close && h > 0.0 && end.is_finite() && end > point && stop.is_none_or(|s| end <= s) {
        return Ok(end);
    }
    check_step_fully(time, start, stop, point, h)
}

/// [`check_step`] without its fast path: every rule, with the message of the first broken.
#[cold]
#[inline(never)]
fn check_step_fully(
    time: f64,
    start: f64,
    stop: Option<f64>,
    point: f64,
    h: f64,
) -> FmiResult<f64> {
    let end = point + h;
    if !(h > 0.0 && h.is_finite()) {
        return Err(FmiError::error(format!(
            "fmi2DoStep: communicationStepSize = {h} must be finite and > 0"
        )));
    }
    if !point.is_finite() {
        return Err(FmiError::error(format!(
            "fmi2DoStep: currentCommunicationPoint = {point} must be finite"
        )));
    }
    let scale = time.abs().max(point.abs()).max(start.abs()).max(h);
    let tolerance = POINT_ROUNDINGS * rounding(scale);
    if (point - time).abs() > tolerance {
        return Err(FmiError::error(format!(
            "fmi2DoStep: currentCommunicationPoint = {point:?} is not the FMU's time {time:?} (a gap of {:e} s, \
             more than the {tolerance:e} s a host's rounding can explain): steps must follow each other",
            point - time
        )));
    }
    if !end.is_finite() {
        return Err(FmiError::error(format!(
            "fmi2DoStep: a step of h = {h:e} from t = {point:e} ends at {end}, not a finite time"
        )));
    }
    if end == point {
        return Err(FmiError::error(format!(
            "fmi2DoStep: communicationStepSize = {h:e} is below the resolution of time at t = {point:?} \
             (f64 spacing {:e} s): the step cannot advance time",
            spacing(point)
        )));
    }
    if let Some(stop) = stop {
        let steps = ((stop - start) / h).max(POINT_ROUNDINGS);
        let tolerance = (steps * rounding(stop.abs().max(start.abs()))).min(0.5 * h);
        if end > stop + tolerance {
            return Err(FmiError::error(format!(
                "fmi2DoStep: a step of h = {h:?} from t = {point:?} ends at {end:?}, {:e} s past the stop time \
                 {stop:?} of fmi2SetupExperiment (more than the {tolerance:e} s of a host's rounding)",
                end - stop
            )));
        }
    }
    Ok(end)
}

/// The distance from `t` to the next f64 away from zero.
fn spacing(t: f64) -> f64 {
    let a = t.abs();
    f64::from_bits(a.to_bits() + 1) - a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accepted(time: f64, point: f64, h: f64) -> bool {
        check_step(time, 0.0, None, point, h).is_ok()
    }

    #[test]
    fn an_accumulating_host_and_a_host_computing_t0_plus_n_h_pass_at_every_magnitude() {
        for t0 in [0.0, -1e6, 1e8, 1.7e9, 1e12] {
            for h in [1e-3, 0.01, 0.1, 1.0 / 3.0] {
                // One FMU per host, each at the end of its last step.
                let (mut accumulated, mut fmu_of_accumulating) = (t0, t0);
                let mut fmu_of_computing = t0;
                for n in 1..=20_000u32 {
                    let computed = t0 + (n - 1) as f64 * h;
                    for (fmu, point) in [
                        (&mut fmu_of_accumulating, accumulated),
                        (&mut fmu_of_computing, computed),
                    ] {
                        let r = check_step(*fmu, t0, None, point, h);
                        assert!(r.is_ok(), "t0 {t0}, h {h}, n {n}: {r:?}");
                        *fmu = point + h;
                    }
                    accumulated += h;
                }
            }
        }
    }

    #[test]
    fn the_fast_path_answers_as_the_full_checks_do() {
        let u = f64::EPSILON;
        let mut cases = 0;
        for time in [0.0f64, 1e-3, 0.5, 10.0, -1e6, 1.7e9, 1e12] {
            for h in [
                1e-3,
                0.01,
                1.0,
                1e-20,
                0.0,
                -1e-3,
                f64::INFINITY,
                f64::NAN,
                1e308,
            ] {
                for offset in [0.0, u, -4.0 * u, 8.0 * u, 9.0 * u, 1e-9, -1e-3] {
                    let point = time + offset * time.abs().max(h.abs().min(1.0));
                    for stop in [None, Some(time + h), Some(time + 0.5 * h), Some(time)] {
                        let fast = check_step(time, 0.0, stop, point, h);
                        let full = check_step_fully(time, 0.0, stop, point, h);
                        match (&fast, &full) {
                            (Ok(a), Ok(b)) => assert_eq!(a.to_bits(), b.to_bits()),
                            (Err(a), Err(b)) => assert_eq!(a.message, b.message),
                            _ => panic!("{time} {point} {h} {stop:?}: {fast:?} / {full:?}"),
                        }
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 7 * 9 * 7 * 4);
    }

    #[test]
    fn a_gap_or_a_repeat_of_one_step_is_refused_at_every_magnitude() {
        for (t, h) in [
            (0.5, 1e-4),
            (1e6, 1e-4),
            (1.7e9, 0.01),
            (-1e6, 0.01),
            (1e12, 1.0),
        ] {
            for point in [t + h, t - h, t + 100.0 * h] {
                let error = check_step(t, 0.0, None, point, h).unwrap_err();
                assert!(error.message.contains("is not the FMU's time"), "{error:?}");
                assert!(error.message.contains(&format!("{t:?}")), "{error:?}");
            }
        }
        // The reproduction of the issue: 1.7e9 + 0.01 + 1.0 after a step to 1.7e9 + 0.01.
        assert!(!accepted(1.7e9 + 0.01, 1.7e9 + 0.01 + 1.0, 0.01));
        assert!(!accepted(1.7e9 + 0.01, 1.7e9 + 0.01 - 1.0, 0.01));
    }

    #[test]
    fn steps_past_the_stop_time_that_cannot_advance_or_end_at_infinity_are_refused() {
        let past = check_step(1.7e9, 1.7e9, Some(1.7e9 + 1.0), 1.7e9, 2.5).unwrap_err();
        assert!(past.message.contains("past the stop time"), "{past:?}");
        // 10^4 steps of 1 ms accumulated end within rounding of the stop time.
        let mut t = 0.0;
        for _ in 0..9_999 {
            t += 1e-3;
        }
        assert!(check_step(t, 0.0, Some(10.0), t, 1e-3).is_ok());
        let frozen = check_step(1e15, 0.0, None, 1e15, 0.01).unwrap_err();
        assert!(frozen.message.contains("cannot advance time"), "{frozen:?}");
        let infinite = check_step(1e308, 0.0, None, 1e308, 1e308).unwrap_err();
        assert!(
            infinite.message.contains("not a finite time"),
            "{infinite:?}"
        );
        assert!(check_step(0.0, 0.0, None, 0.0, f64::INFINITY).is_err());
    }
}

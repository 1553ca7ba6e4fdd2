use super::*;
use super::{bs3, dop853, dopri5, embedded};

const ADAPTIVE: [Method; 3] = [Method::Dopri5, Method::Dop853, Method::Auto];

fn settings(method: Method) -> SolverSettings {
    SolverSettings {
        method,
        ..SolverSettings::default()
    }
}

fn rk4(fixed_step: f64) -> SolverSettings {
    SolverSettings {
        method: Method::Rk4,
        fixed_step,
    }
}

/// x'' = -x as (x, v): x(t) = cos t, v(t) = -sin t.
fn oscillator(_t: f64, x: &[f64], dx: &mut [f64]) {
    dx[0] = x[1];
    dx[1] = -x[0];
}

fn oscillator_error(method: Method, rtol: f64, end: f64) -> f64 {
    let mut integrator = Integrator::new(&[1.0, 1.0]);
    let mut x = [1.0, 0.0];
    integrator
        .integrate(settings(method), rtol, &mut oscillator, 0.0, end, &mut x)
        .unwrap();
    (x[0] - end.cos()).abs().max((x[1] + end.sin()).abs())
}

#[test]
fn rk4_lands_on_the_end_time_with_fourth_order_accuracy() {
    // x' = -x, x(0) = 1: x(1) = e^-1.
    let errors: Vec<f64> = [0.1, 0.05]
        .iter()
        .map(|&step| {
            let mut integrator = Integrator::new(&[1.0]);
            let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = -x[0];
            let mut x = [1.0];
            integrator
                .integrate(rk4(step), 1e-6, &mut f, 0.0, 1.0, &mut x)
                .unwrap();
            (x[0] - (-1.0f64).exp()).abs()
        })
        .collect();
    let order = (errors[0] / errors[1]).log2();
    assert!((3.8..4.2).contains(&order), "observed order {order}");
}

#[test]
fn rk4_uses_equal_internal_steps_no_larger_than_asked() {
    let mut integrator = Integrator::new(&[1.0]);
    let mut times = Vec::new();
    let mut f = |t: f64, _x: &[f64], dx: &mut [f64]| {
        times.push(t);
        dx[0] = 1.0;
    };
    let mut x = [0.0];
    integrator
        .integrate(rk4(0.1), 1e-6, &mut f, 2.0, 0.25, &mut x)
        .unwrap();
    // Three steps of 1/12 s, four evaluations each, after the derivative at the start.
    assert_eq!(integrator.statistics().evaluations, 13);
    assert!((x[0] - 0.25).abs() < 1e-15);
    assert_eq!(*times.last().unwrap(), 2.25);
}

#[test]
fn rk4_stops_at_the_last_finite_state() {
    let mut integrator = Integrator::new(&[1.0]);
    let mut f = |t: f64, _x: &[f64], dx: &mut [f64]| dx[0] = if t > 0.5 { f64::NAN } else { 1.0 };
    let mut x = [0.0];
    let failure = integrator
        .integrate(rk4(0.1), 1e-6, &mut f, 0.0, 1.0, &mut x)
        .unwrap_err();
    let SolverFailure::NonFinite { time } = failure else {
        panic!("{failure:?}")
    };
    assert!(time > 0.4 && time <= 0.5 + 1e-12, "{time}");
    assert!(x[0].is_finite() && (x[0] - time).abs() < 1e-12);
}

#[test]
fn rk4_refuses_a_step_of_more_internal_steps_than_the_bound_before_taking_any() {
    let mut integrator = Integrator::new(&[1.0, 1.0]);
    let mut x = [1.0, 0.0];
    let h = 1e-3 * (MAX_INTERNAL_STEPS as f64 + 1.0);
    let failure = integrator
        .integrate(rk4(1e-3), 1e-6, &mut oscillator, 3.0, h, &mut x)
        .unwrap_err();
    assert_eq!(failure, SolverFailure::TooManySteps { time: 3.0 });
    assert_eq!(x, [1.0, 0.0]);
    assert_eq!(integrator.statistics().accepted_steps, 0);
}

#[test]
fn adaptive_methods_reach_their_order_of_accuracy_per_tolerance() {
    // Over 20 s of oscillation the global error follows the tolerance: smaller for a
    // smaller tolerance, and within a modest factor of it.
    for method in ADAPTIVE {
        let errors: Vec<f64> = [1e-4, 1e-6, 1e-8, 1e-10]
            .iter()
            .map(|&rtol| oscillator_error(method, rtol, 20.0))
            .collect();
        for (pair, rtol) in errors.windows(2).zip([1e-4, 1e-6, 1e-8]) {
            assert!(pair[1] < pair[0] / 10.0, "{method:?}: {errors:?}");
            assert!(pair[0] < 100.0 * rtol, "{method:?} at {rtol}: {errors:?}");
        }
    }
}

#[test]
fn adaptive_methods_land_exactly_on_the_end_time() {
    for method in ADAPTIVE {
        let mut integrator = Integrator::new(&[1.0]);
        let mut last_time = 0.0;
        // x' = 1 is integrated exactly, so x(end) - x(0) is the sum of the steps.
        let mut f = |t: f64, _x: &[f64], dx: &mut [f64]| {
            last_time = t;
            dx[0] = 1.0;
        };
        let mut x = [0.0];
        integrator
            .integrate(settings(method), 1e-8, &mut f, 0.1, 0.7, &mut x)
            .unwrap();
        // The pairs with first same as last evaluate the end itself; `auto`'s Ralston 3(2)
        // leaves the derivative at the target to the next step.
        if method != Method::Auto {
            assert_eq!(last_time, 0.1 + 0.7, "{method:?}");
        }
        assert!((x[0] - 0.7).abs() < 1e-15, "{method:?}: {}", x[0]);
    }
}

#[test]
fn error_control_rejects_steps_and_still_meets_the_tolerance() {
    // A carried step size far too large for a fast oscillation: rejections, then accuracy.
    for method in ADAPTIVE {
        let mut integrator = Integrator::new(&[1.0, 1.0]);
        integrator.restore(Carried {
            next_step: [5.0; PAIR_COUNT],
        });
        let mut fast = |_t: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = 50.0 * x[1];
            dx[1] = -50.0 * x[0];
        };
        let mut x = [1.0, 0.0];
        integrator
            .integrate(settings(method), 1e-9, &mut fast, 0.0, 1.0, &mut x)
            .unwrap();
        assert!(integrator.statistics().rejected_steps > 0, "{method:?}");
        assert!((x[0] - 50f64.cos()).abs() < 1e-6, "{method:?}: {}", x[0]);
    }
}

#[test]
fn step_size_carries_over_and_the_end_derivative_starts_the_next_call() {
    for (method, pair, stages) in [(Method::Dopri5, 2, 6), (Method::Dop853, 3, 12)] {
        let mut integrator = Integrator::new(&[1.0, 1.0]);
        let mut x = [1.0, 0.0];
        let s = settings(method);
        integrator
            .integrate(s, 1e-6, &mut oscillator, 0.0, 1.0, &mut x)
            .unwrap();
        let carried = integrator.carried().next_step[pair];
        assert!(carried > 0.01, "{method:?}: {carried}");
        // One communication step much shorter than the carried step: one internal step,
        // starting from the remembered derivative.
        let before = integrator.statistics();
        integrator
            .integrate(s, 1e-6, &mut oscillator, 1.0, 1e-3, &mut x)
            .unwrap();
        let after = integrator.statistics();
        assert_eq!(after.accepted_steps - before.accepted_steps, 1);
        assert_eq!(after.evaluations - before.evaluations, stages, "{method:?}");
        assert!(
            integrator.carried().next_step[pair] >= carried,
            "{method:?}"
        );
        // A next communication point that differs from 1 + 1e-3 by rounding is the same point.
        let rounded = (1.0 + 1e-3) * (1.0 + f64::EPSILON);
        assert_ne!(rounded, 1.0 + 1e-3);
        integrator
            .integrate(s, 1e-6, &mut oscillator, rounded, 1e-3, &mut x)
            .unwrap();
        let rounding = integrator.statistics();
        assert_eq!(
            rounding.evaluations - after.evaluations,
            stages,
            "{method:?}"
        );
        // Forgetting the derivative (a value was set) costs one evaluation more.
        integrator.restart();
        integrator
            .integrate(s, 1e-6, &mut oscillator, rounded + 1e-3, 1e-3, &mut x)
            .unwrap();
        let again = integrator.statistics();
        assert_eq!(
            again.evaluations - rounding.evaluations,
            stages + 1,
            "{method:?}"
        );
    }
}

#[test]
fn remembered_derivative_is_not_used_for_another_state_or_time() {
    let mut integrator = Integrator::new(&[1.0, 1.0]);
    let mut x = [1.0, 0.0];
    let s = settings(Method::Dopri5);
    integrator
        .integrate(s, 1e-6, &mut oscillator, 0.0, 0.5, &mut x)
        .unwrap();
    let before = integrator.statistics().evaluations;
    let mut other = [0.5, 0.5];
    integrator
        .integrate(s, 1e-6, &mut oscillator, 0.5, 1e-3, &mut other)
        .unwrap();
    assert_eq!(integrator.statistics().evaluations - before, 7);
}

#[test]
fn finite_time_blow_up_stops_before_the_singularity_at_the_last_accepted_point() {
    // x' = x^2, x(0) = 1: x = 1 / (1 - t) is infinite at t = 1.
    for method in ADAPTIVE {
        let mut integrator = Integrator::new(&[1.0]);
        let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = x[0] * x[0];
        let mut x = [1.0];
        let failure = integrator
            .integrate(settings(method), 1e-8, &mut f, 0.0, 2.0, &mut x)
            .unwrap_err();
        // The numerical solution reaches its singularity within the tolerance of t = 1.
        let time = failure.time();
        assert!((time - 1.0).abs() < 1e-6, "{method:?}: {failure:?}");
        assert!(x[0].is_finite() && x[0] > 1e6, "{method:?}: {}", x[0]);
        assert!(
            failure.to_string().contains(&format!("t = {time}")),
            "{failure}"
        );
    }
}

#[test]
fn a_non_finite_region_ahead_is_reported_as_non_finite_where_the_solution_reaches_it() {
    // x' = 1, but the right-hand side is NaN beyond x = 2, reached at t = 2.
    for method in ADAPTIVE {
        let mut integrator = Integrator::new(&[1.0]);
        let mut f =
            |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = if x[0] > 2.0 { f64::NAN } else { 1.0 };
        let mut x = [0.0];
        let failure = integrator
            .integrate(settings(method), 1e-8, &mut f, 0.0, 3.0, &mut x)
            .unwrap_err();
        let SolverFailure::NonFinite { time } = failure else {
            panic!("{method:?}: {failure:?}")
        };
        assert!((time - 2.0).abs() < 1e-9, "{method:?}: {time}");
        assert!((x[0] - time).abs() < 1e-12);
    }
}

#[test]
fn a_non_finite_derivative_at_the_start_fails_without_moving() {
    let mut integrator = Integrator::new(&[1.0]);
    let mut f = |_t: f64, _x: &[f64], dx: &mut [f64]| dx[0] = f64::INFINITY;
    let mut x = [4.0];
    let failure = integrator
        .integrate(settings(Method::Dop853), 1e-8, &mut f, 1.5, 1.0, &mut x)
        .unwrap_err();
    assert_eq!(failure, SolverFailure::NonFinite { time: 1.5 });
    assert_eq!(x, [4.0]);
}

#[test]
fn more_internal_steps_than_the_bound_stop_at_the_last_accepted_point() {
    let mut integrator = Integrator::new(&[1.0, 1.0]);
    let mut x = [1.0, 0.0];
    let failure = integrator
        .integrate(
            settings(Method::Dopri5),
            1e-12,
            &mut oscillator,
            0.0,
            1e9,
            &mut x,
        )
        .unwrap_err();
    let SolverFailure::TooManySteps { time } = failure else {
        panic!("{failure:?}")
    };
    assert!(time > 0.0 && time < 1e9);
    assert!(
        (x[0] - time.cos()).abs() < 1e-6,
        "{} vs {}",
        x[0],
        time.cos()
    );
    let s = integrator.statistics();
    assert_eq!(s.accepted_steps + s.rejected_steps, MAX_INTERNAL_STEPS);
}

#[test]
fn a_communication_step_below_time_resolution_is_taken_not_refused() {
    for method in ADAPTIVE {
        let mut integrator = Integrator::new(&[1.0, 1.0]);
        let mut x = [1.0, 0.0];
        integrator
            .integrate(settings(method), 1e-8, &mut oscillator, 1.0, 1e-15, &mut x)
            .unwrap();
        assert!((x[0] - 1.0).abs() < 1e-14 && x[1].abs() < 1e-14);
    }
}

#[test]
fn reset_forgets_the_step_size_and_the_counters() {
    let mut integrator = Integrator::new(&[1.0, 1.0]);
    let mut x = [1.0, 0.0];
    integrator
        .integrate(
            settings(Method::Dopri5),
            1e-6,
            &mut oscillator,
            0.0,
            1.0,
            &mut x,
        )
        .unwrap();
    integrator.reset();
    assert_eq!(integrator.carried(), Carried::default());
    assert_eq!(integrator.statistics(), Statistics::default());
}

#[test]
fn tableaus_satisfy_the_row_sum_and_first_order_conditions() {
    use embedded::ErrorEstimate;
    for (name, tableau) in [
        ("ralston", &bs3::RALSTON),
        ("bs3", &bs3::TABLEAU),
        ("dopri5", &dopri5::TABLEAU),
        ("dop853", &dop853::TABLEAU),
    ] {
        let stages = tableau.b.len();
        assert_eq!(tableau.c.len(), stages, "{name}");
        assert_eq!(tableau.a.len(), stages, "{name}");
        // Each node is the row sum of its coefficients; the weights sum to one.
        for (i, row) in tableau.a.iter().enumerate() {
            assert_eq!(row.len(), i, "{name} row {i}");
            let sum: f64 = row.iter().sum();
            assert!((sum - tableau.c[i]).abs() < 1e-14, "{name} row {i}: {sum}");
        }
        assert!(
            (tableau.b.iter().sum::<f64>() - 1.0).abs() < 1e-14,
            "{name}"
        );
        // An error estimate is a difference of two consistent solutions: its weights sum to 0.
        let estimates: Vec<&[f64]> = match tableau.error {
            ErrorEstimate::Embedded(e) => vec![e],
            ErrorEstimate::Dop853 { e5, e3 } => vec![e5, e3],
        };
        for e in estimates {
            assert!(e.len() == stages + 1 || e.len() == stages, "{name}");
            assert!(
                e.iter().sum::<f64>().abs() < 1e-14,
                "{name}: {}",
                e.iter().sum::<f64>()
            );
        }
    }
}

#[test]
fn the_derivative_at_the_point_reached_is_known_after_success_and_failure() {
    let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| dx[0] = x[0] * x[0];
    for method in Method::ALL {
        let mut integrator = Integrator::new(&[1.0]);
        let mut x = [1.0];
        integrator
            .integrate(settings(method), 1e-8, &mut f, 0.0, 0.5, &mut x)
            .unwrap();
        assert_eq!(
            integrator.derivative(),
            Some(&[x[0] * x[0]][..]),
            "{method:?}"
        );
        integrator
            .integrate(settings(method), 1e-8, &mut f, 0.5, 1.0, &mut x)
            .unwrap_err();
        assert_eq!(
            integrator.derivative(),
            Some(&[x[0] * x[0]][..]),
            "{method:?}"
        );
        integrator.restart();
        assert_eq!(integrator.derivative(), None);
    }
}

/// `auto`'s landing step (Ralston 3(2)) accepts the target before its derivative is known:
/// a host that sets new inputs there would make it useless. A derivative that is not finite
/// there is still never used: the next step evaluates it first and fails where it is,
/// without moving.
#[test]
fn a_landed_point_whose_derivative_is_not_finite_fails_the_next_step_without_moving() {
    // x' = 1 before t = 1 and NaN from there: every stage of a step to t = 1 is finite.
    let mut f = |t: f64, _x: &[f64], dx: &mut [f64]| dx[0] = if t < 1.0 { 1.0 } else { f64::NAN };
    let mut integrator = Integrator::new(&[1.0]);
    let mut x = [0.0];
    let (target, next) = (1.0, 1.001);
    let s = settings(Method::Auto);
    integrator
        .advance::<AnyCount>(s, 1e-8, &mut f, &mut x, 0.999, (target, target))
        .unwrap();
    assert_eq!(
        integrator.derivative(),
        None,
        "accepted before its derivative is known"
    );
    let landed = x;
    let evaluations = integrator.statistics().evaluations;
    assert_eq!(
        evaluations, 4,
        "start, first step size, two stages: not the end"
    );
    let failure = integrator
        .advance::<AnyCount>(s, 1e-8, &mut f, &mut x, target, (next, next))
        .unwrap_err();
    assert_eq!(failure, SolverFailure::NonFinite { time: target });
    assert_eq!(x, landed);
    assert!((x[0] - 0.001).abs() < 1e-15);
    assert_eq!(integrator.derivative(), None);
}

/// A system at rest has tiny derivatives, where the starting-step heuristic falls back to
/// its smallest guess: at t = 1.7e9 s that guess (1e-6 s) is 4 ulps, which the step loop
/// used to refuse as too small. Every method now runs from 1e8, 1.7e9 and -1e6 s as from 0:
/// at rest it stays there, and a swinging pendulum follows bitwise the trajectory of the run
/// from 0 over the same steps (internal steps are measured from the start of each call).
#[test]
fn every_method_runs_at_epoch_like_times_as_at_zero() {
    // x'' = -sin x.
    fn pendulum(_t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0].sin();
    }
    // Communication steps of 0.01 s accumulated from t0: at t = 1.7e9 each is 0.01 only to
    // within half an ulp (1.2e-7 s), so the run from 0 takes the same steps as a host at t0
    // does, t_(k+1) - t_k (exact differences).
    let steps = |t0: f64, h: f64| -> Vec<f64> {
        let mut t = t0;
        (0..(2.0 / h) as usize)
            .map(|_| {
                let next = t + h;
                let step = next - t;
                t = next;
                step
            })
            .collect()
    };
    let run = |t0: f64, steps: &[f64], method: Method, start: [f64; 2]| {
        // rk4 with internal steps of at most 3 ms: 0.01 s and its roundings at t0 take 4
        // (with 1 ms, 0.01 s rounded up at t0 would rightly take 11 where 0.01 takes 10).
        let solver = match method {
            Method::Rk4 => rk4(0.003),
            _ => settings(method),
        };
        let mut integrator = Integrator::new(&[1.0, 1.0]);
        let mut x = start;
        let mut trajectory = Vec::new();
        let mut t = t0;
        for &h in steps {
            integrator
                .integrate(solver, 1e-8, &mut pendulum, t, h, &mut x)
                .unwrap_or_else(|failure| panic!("{method:?} from t0 = {t0}: {failure}"));
            t += h;
            trajectory.extend(x);
        }
        trajectory
    };
    for method in Method::ALL {
        for t0 in [1e8, 1.7e9, -1e6] {
            for h in [0.01, 0.25] {
                let steps = steps(t0, h);
                assert!(run(t0, &steps, method, [0.0; 2]).iter().all(|&x| x == 0.0));
                assert_eq!(
                    run(0.0, &steps, method, [1.0, 0.0]),
                    run(t0, &steps, method, [1.0, 0.0]),
                    "{method:?} from {t0} in steps of {h}"
                );
            }
        }
    }
}

/// Without states nothing limits the step: a step of 1.7e308 proposes ten times that for
/// the next, which must stay finite so that an FMU state can carry it.
#[test]
fn the_carried_step_size_stays_finite_after_a_huge_step_without_states() {
    for method in ADAPTIVE {
        let mut integrator = Integrator::new(&[]);
        let mut f = |_t: f64, _x: &[f64], _dx: &mut [f64]| {};
        integrator
            .integrate(settings(method), 1e-6, &mut f, 0.0, 1.7e308, &mut [])
            .unwrap();
        assert!(
            integrator.carried().next_step.iter().all(|h| h.is_finite()),
            "{method:?}"
        );
    }
}

/// Communication points 1 ms apart on the oscillator, answered by steps that end past them:
/// the error at every point stays within the bound of the landing runs above, and the work
/// is that of the error control, not of the communication grid.
#[test]
fn held_steps_answer_the_points_inside_them_within_the_tolerance() {
    for (method, rtol) in [
        (Method::Dop853, 1e-8),
        (Method::Dop853, 1e-10),
        (Method::Dopri5, 1e-8),
        (Method::Auto, 1e-8),
        (Method::Auto, 1e-6),
    ] {
        let mut integrator = Integrator::new(&[1.0, 1.0]);
        let mut x = [1.0, 0.0];
        let mut worst: f64 = 0.0;
        for k in 0..20_000 {
            let (now, target) = (k as f64 * 1e-3, (k + 1) as f64 * 1e-3);
            integrator
                .advance::<AnyCount>(
                    settings(method),
                    rtol,
                    &mut oscillator,
                    &mut x,
                    now,
                    (target, f64::INFINITY),
                )
                .unwrap();
            worst = worst.max((x[0] - target.cos()).abs().max((x[1] + target.sin()).abs()));
        }
        assert!(worst < 100.0 * rtol, "{method:?} at {rtol}: {worst:e}");
        let work = integrator.statistics();
        // Far fewer steps than communication points.
        assert!(work.accepted_steps < 2_000, "{method:?}: {work:?}");
        eprintln!("{method:?} {rtol:e}: worst {worst:e}, {work:?}");
    }
}

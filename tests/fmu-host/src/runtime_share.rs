//! The runtime's share of `fmi2DoStep`: how much of a step is the runtime's own work
//! (entry, time checks, the integrator's kernels and step-size control, finiteness checks)
//! beyond the model's equations, measured in one process (issue 11 item 3).
//!
//! The step and the bare evaluations it is compared with are timed in the same process,
//! next to each other in rounds: the machine's speed changes between processes (by up to
//! 1.5x on a shared virtual machine), so that a step timed in one process and an evaluation
//! timed in another give a share that moves with it. Each round runs the native host's run
//! (`build-fmu/bench/native_host.c`: 10 000 steps of 1 ms from the start values, default
//! solver and tolerance; with the inputs unchanged, or as a closed loop that sets every input
//! before each step, alternating between its start value and 1e-3 more) on a fresh instance,
//! then `fmi2SetReal` alone as often (closed loop), then the bare `derivatives::<f64>` and
//! `outputs::<f64>` once on the states and inputs after each of that run's steps (the bare
//! evaluations first in every other round). A round's share uses that round's times only;
//! the figure is the median of the rounds' shares. Times are the thread's CPU time.

use fmu_core::solver::settings::Method;
use fmu_core::{Model, Slices};

use crate::{evaluations_in, initialized, Fmi2, Slave, OK};

const H: f64 = 1e-3;
const STEPS: usize = 10_000;
const ROUNDS: usize = 9;

/// One round's times per step [ns], each measured next to the others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Round {
    /// `fmi2DoStep`, with `fmi2SetReal` of every input before it in a closed loop.
    pub pair: f64,
    /// `fmi2SetReal` of every input alone (0 with the inputs unchanged).
    pub set_real: f64,
    /// One bare evaluation of the derivatives.
    pub derivatives: f64,
    /// One bare evaluation of the outputs.
    pub outputs: f64,
}

impl Round {
    fn step(&self) -> f64 {
        self.pair - self.set_real
    }

    /// The runtime's share of this round's step beyond `evaluations` bare evaluations of the
    /// derivatives (the outputs, computed after every step, count as the runtime's work),
    /// and beyond those and one bare evaluation of the outputs (the outputs counted as the
    /// model's equations, which they are).
    pub fn shares(&self, evaluations: f64) -> (f64, f64) {
        let (step, derivatives) = (self.step(), evaluations * self.derivatives);
        (
            (step - derivatives) / step,
            (step - derivatives - self.outputs) / step,
        )
    }
}

/// A run's figures over its rounds: each time the median of the rounds', each share the
/// median of the rounds' shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Share {
    pub step: f64,
    pub derivatives: f64,
    pub outputs: f64,
    /// Outputs as the runtime's work.
    pub share: f64,
    /// Outputs as the model's work.
    pub share_beyond_outputs: f64,
}

impl Share {
    pub fn of(rounds: &[Round], evaluations: f64) -> Share {
        let median_of = |f: &dyn Fn(&Round) -> f64| median(rounds.iter().map(f).collect());
        Share {
            step: median_of(&|r| r.step()),
            derivatives: median_of(&|r| r.derivatives),
            outputs: median_of(&|r| r.outputs),
            share: median_of(&|r| r.shares(evaluations).0),
            share_beyond_outputs: median_of(&|r| r.shares(evaluations).1),
        }
    }
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Prints, for the run with the inputs unchanged and for the closed loop (a model with
/// inputs), the line `SHARE model run step_ns evaluations_per_step derivatives_ns outputs_ns
/// share share_beyond_outputs` (run `unchanged` or `closed-loop`, shares as fractions) for
/// `cargo xtask bench`. Nothing for a model without states.
pub fn print_runtime_share<M: Model>(api: Fmi2) {
    let decl = &M::DECLARATION;
    if decl.states.is_empty() {
        return;
    }
    let runs = [false, true].into_iter();
    for closed_loop in runs.filter(|&closed| !closed || !decl.inputs.is_empty()) {
        let run = Run::new::<M>(closed_loop);
        let trajectory = run.record::<M>(api);
        let rounds: Vec<Round> = (0..ROUNDS)
            .map(|r| run.round::<M>(api, &trajectory, r % 2 == 1))
            .collect();
        let figures = Share::of(&rounds, trajectory.evaluations);
        println!(
            "SHARE {} {} {:.1} {:.3} {:.2} {:.2} {:.4} {:.4}",
            decl.name,
            if closed_loop {
                "closed-loop"
            } else {
                "unchanged"
            },
            figures.step,
            trajectory.evaluations,
            figures.derivatives,
            figures.outputs,
            figures.share,
            figures.share_beyond_outputs,
        );
    }
}

/// One of the native host's runs: which inputs it sets before each step.
struct Run {
    closed_loop: bool,
    input_vrs: Vec<u32>,
    start: Vec<f64>,
    changed: Vec<f64>,
}

/// The states and inputs after each step of a run, and its evaluations per step.
struct Trajectory {
    states: Vec<f64>,
    inputs: Vec<f64>,
    evaluations: f64,
}

impl Run {
    fn new<M: Model>(closed_loop: bool) -> Run {
        let inputs = M::DECLARATION.inputs;
        let start: Vec<f64> = inputs.iter().map(|u| u.start).collect();
        Run {
            closed_loop,
            input_vrs: inputs.iter().map(|u| u.value_reference).collect(),
            changed: start.iter().map(|u| u + 1e-3).collect(),
            start,
        }
    }

    /// The inputs over step `k`.
    fn inputs(&self, k: usize) -> &[f64] {
        if self.closed_loop && k % 2 == 1 {
            &self.changed
        } else {
            &self.start
        }
    }

    fn instance<M: Model>(&self, api: Fmi2) -> Slave {
        initialized::<M>(
            api,
            Method::DEFAULT,
            M::DECLARATION.default_experiment.tolerance,
        )
    }

    /// `fmi2SetReal` of every input before step `k` in a closed loop, then the step.
    fn step(&self, slave: &Slave, k: usize) {
        if self.closed_loop {
            assert_eq!(slave.set_real(&self.input_vrs, self.inputs(k)), OK);
        }
        assert_eq!(slave.do_step(k as f64 * H, H), OK, "{:?}", slave.take_log());
    }

    /// The run once, untimed: the states after each step (the run is deterministic: every
    /// round's instance goes through the same ones) and the evaluations it logs.
    fn record<M: Model>(&self, api: Fmi2) -> Trajectory {
        let decl = &M::DECLARATION;
        let vrs: Vec<u32> = decl.states.iter().map(|s| s.value_reference).collect();
        let (n, m) = (vrs.len(), self.input_vrs.len());
        let slave = self.instance::<M>(api);
        let mut states = vec![0.0; n * STEPS];
        let mut inputs = Vec::with_capacity(m * STEPS);
        for (k, x) in states.chunks_exact_mut(n).enumerate() {
            self.step(&slave, k);
            assert_eq!(slave.get_real(&vrs, x), OK);
            inputs.extend_from_slice(self.inputs(k));
        }
        assert_eq!(slave.set_debug_logging(true, &["logEvents"]), OK);
        slave.terminate();
        let evaluations = slave
            .take_log()
            .iter()
            .find_map(|line| evaluations_in(&line.message))
            .expect("fmi2Terminate logs the number of evaluations under logEvents");
        Trajectory {
            states,
            inputs,
            evaluations: evaluations as f64 / STEPS as f64,
        }
    }

    /// One round (the bare evaluations first when `bare_first`).
    fn round<M: Model>(&self, api: Fmi2, trajectory: &Trajectory, bare_first: bool) -> Round {
        let bare = || bare_evaluations::<M>(trajectory);
        let (derivatives, outputs) = if bare_first { bare() } else { (0.0, 0.0) };
        let slave = self.instance::<M>(api);
        let pair = per_step(|| (0..STEPS).for_each(|k| self.step(&slave, k)));
        let set_real = if self.closed_loop {
            per_step(|| {
                (0..STEPS).for_each(|k| {
                    assert_eq!(slave.set_real(&self.input_vrs, self.inputs(k)), OK);
                })
            })
        } else {
            0.0
        };
        let (derivatives, outputs) = if bare_first {
            (derivatives, outputs)
        } else {
            bare()
        };
        Round {
            pair,
            set_real,
            derivatives,
            outputs,
        }
    }
}

/// One bare evaluation of the derivatives and one of the outputs [ns], on each step's
/// states and inputs.
fn bare_evaluations<M: Model>(trajectory: &Trajectory) -> (f64, f64) {
    let decl = &M::DECLARATION;
    let parameters: Vec<f64> = decl.parameters.iter().map(|p| p.start).collect();
    let (n, m) = (decl.states.len(), decl.inputs.len());
    let points = || {
        let inputs = (0..STEPS).map(|k| &trajectory.inputs[k * m..(k + 1) * m]);
        trajectory.states.chunks_exact(n).zip(inputs)
    };
    let p = std::hint::black_box(&parameters[..]);
    let mut dx = vec![0.0; n];
    let derivatives = per_step(|| {
        for (x, u) in points() {
            M::slice_derivatives(p, std::hint::black_box(u), std::hint::black_box(x), &mut dx);
            std::hint::black_box(&mut dx);
        }
    });
    let mut y = vec![0.0; decl.outputs.len()];
    let outputs = per_step(|| {
        for (x, u) in points() {
            M::slice_outputs(p, std::hint::black_box(u), std::hint::black_box(x), &mut y);
            std::hint::black_box(&mut y);
        }
    });
    (derivatives, outputs)
}

/// The thread's CPU time of `run` [ns] per step of a run (time the thread waited for a core
/// is not counted: other processes on the machine).
fn per_step(run: impl FnOnce()) -> f64 {
    let start = thread_cpu_ns();
    run();
    (thread_cpu_ns() - start) / STEPS as f64
}

fn thread_cpu_ns() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and a writable timespec.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(status, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    t.tv_sec as f64 * 1e9 + t.tv_nsec as f64
}

#[cfg(test)]
mod tests {
    use super::{Round, Share};

    fn round(step: f64, derivatives: f64, outputs: f64) -> Round {
        // A closed loop: fmi2SetReal's own 10 ns come off the pair.
        Round {
            pair: step + 10.0,
            set_real: 10.0,
            derivatives,
            outputs,
        }
    }

    #[test]
    fn the_runtime_share_is_the_step_beyond_its_evaluations() {
        // 100 ns with 3 evaluations of 20 ns: 40 ns of the runtime's own; the 10 ns of the
        // outputs counted as the model's work leave 30 ns.
        assert_eq!(round(100.0, 20.0, 10.0).shares(3.0), (0.4, 0.3));
        assert_eq!(round(100.0, 20.0, 0.0).shares(0.0), (1.0, 1.0));
        // A model without outputs (nothing to evaluate, 0 ns).
        assert_eq!(round(50.0, 10.0, 0.0).shares(1.0), (0.8, 0.8));
    }

    #[test]
    fn a_share_is_the_median_of_the_rounds_shares_not_of_the_medians() {
        // The second round on a machine 1.5x slower: its share is the first's.
        let rounds = [
            round(100.0, 20.0, 10.0),
            round(150.0, 30.0, 15.0),
            round(200.0, 60.0, 0.0),
        ];
        let share = Share::of(&rounds, 1.0);
        assert_eq!(
            (share.step, share.derivatives, share.outputs),
            (150.0, 30.0, 10.0)
        );
        // Shares 0.8, 0.8, 0.7 (of the medians: 0.8 too) and 0.7, 0.7, 0.7 beyond the
        // outputs (of the medians: (150 - 30 - 10) / 150 = 0.733).
        assert_eq!(share.share, 0.8);
        assert_eq!(share.share_beyond_outputs, 0.7);
        assert!(Share::of(&[], 1.0).share.is_nan());
    }
}

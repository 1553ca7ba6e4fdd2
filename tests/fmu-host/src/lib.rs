//! `fmu-host`: a minimal FMI 2.0 Co-Simulation host in Rust, for this workspace's own tests
//! and benchmarks.
//!
//! A test or benchmark of a model crate links the model's rlib and gets its `extern "C"`
//! entry points with [`linked_fmi2!`]; [`Slave`] then drives one instance through them the
//! way a host does, collecting its log messages. The crate also installs a counting global
//! allocator, so that [`allocations_during`] can prove that a call allocates nothing.
//!
//! It is not a general host (no archive, no `dlopen`: the Python tests use fmpy, libcosim and
//! Ecos on the packaged `.fmu` files for that) and never part of an FMU: only tests, benches
//! and `cargo xtask bench` depend on it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_void, CStr, CString};
use std::time::Instant;

use fmu_core::c_types::*;
use fmu_core::solver::settings::{Method, SOLVER_VALUE_REFERENCE};
use fmu_core::Model;

pub mod runtime_share;

/// The 44 entry points of one FMU as function pointers, generated from fmu-core's table of
/// the FMI 2.0 functions ([`fmu_core::fmi2_api`]).
pub use fmu_core::fmi2_api::Functions as Fmi2;

/// The [`Fmi2`] entry points of the one model linked into this binary (its rlib defines the
/// `fmi2*` symbols; name the crate somewhere, e.g. for its declaration, so that it is linked).
#[macro_export]
macro_rules! linked_fmi2 {
    () => {
        $crate::__fmu_core::linked_fmi2!()
    };
}

#[doc(hidden)]
pub use fmu_core as __fmu_core;

/// The tests `do_step_allocates_nothing_with_any_solver` and
/// `a_reused_fmu_state_is_saved_and_restored_without_allocating` of one model, for its
/// `tests/no_allocation.rs`: `fmu_host::no_allocation_test!(my_model::MyModel);`.
#[macro_export]
macro_rules! no_allocation_test {
    ($model:ty) => {
        #[test]
        fn do_step_allocates_nothing_with_any_solver() {
            $crate::assert_do_step_allocates_nothing::<$model>($crate::linked_fmi2!());
        }

        #[test]
        fn a_reused_fmu_state_is_saved_and_restored_without_allocating() {
            $crate::assert_reused_fmu_state_allocates_nothing::<$model>($crate::linked_fmi2!());
        }
    };
}

/// The `main` of one model's `benches/do_step.rs` (`harness = false`), run by `cargo xtask
/// bench`: `fmu_host::do_step_bench!(my_model::MyModel);`.
#[macro_export]
macro_rules! do_step_bench {
    ($model:ty) => {
        fn main() {
            $crate::print_do_step_timings::<$model>($crate::linked_fmi2!());
            $crate::print_environment_cost::<$model>($crate::linked_fmi2!());
            $crate::runtime_share::print_runtime_share::<$model>($crate::linked_fmi2!());
        }
    };
}

// ---------------------------------------------------------------------------------------
// Counting allocator
// ---------------------------------------------------------------------------------------

thread_local! {
    // Const-initialised and without a destructor: reading it never allocates.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting allocations per thread.
pub struct CountingAllocator;

fn count_allocation() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every call forwards to `System` with the same arguments.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_allocation();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_allocation();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Runs `f` and returns its result with the number of heap allocations (and reallocations)
/// it made on this thread.
pub fn allocations_during<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = ALLOCATIONS.with(Cell::get);
    let result = f();
    (result, ALLOCATIONS.with(Cell::get) - before)
}

// ---------------------------------------------------------------------------------------
// One instance
// ---------------------------------------------------------------------------------------

/// A message the FMU sent to the logger.
#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    pub status: fmi2Status,
    pub category: String,
    pub message: String,
}

fn text(ptr: *const c_char) -> String {
    if ptr.is_null() {
        return String::new();
    }
    // SAFETY: the FMU passes NUL-terminated strings that live during the call.
    unsafe { CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}

/// The logger: the component environment is the slave's `RefCell<Vec<LogLine>>`.
unsafe extern "C" fn collect(
    environment: fmi2ComponentEnvironment,
    _instance_name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let log = &*(environment as *const RefCell<Vec<LogLine>>);
    log.borrow_mut().push(LogLine {
        status,
        category: text(category),
        message: text(message),
    });
}

/// One instance of the linked model, freed on drop.
pub struct Slave {
    api: Fmi2,
    component: fmi2Component,
    // Boxed: the FMU keeps pointers to both for the instance's lifetime.
    _functions: Box<fmi2CallbackFunctions>,
    log: Box<RefCell<Vec<LogLine>>>,
}

impl Slave {
    /// `fmi2Instantiate` as Co-Simulation with the model's GUID; `None` when refused.
    pub fn instantiate<M: Model>(api: Fmi2, logging_on: bool) -> Option<Slave> {
        let log = Box::new(RefCell::new(Vec::new()));
        let functions = Box::new(fmi2CallbackFunctions {
            logger: logger_without_arguments(collect),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const RefCell<Vec<LogLine>> as *mut c_void,
        });
        let name = CString::new("fmu-host").ok()?;
        let guid = CString::new(fmu_core::guid::<M>()).ok()?;
        // SAFETY: valid strings and callbacks that outlive the instance.
        let component = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &*functions,
                FMI2_FALSE,
                logging_on as fmi2Boolean,
            )
        };
        (!component.is_null()).then_some(Slave {
            api,
            component,
            _functions: functions,
            log,
        })
    }

    /// The messages logged so far, emptying the log.
    pub fn take_log(&self) -> Vec<LogLine> {
        std::mem::take(&mut self.log.borrow_mut())
    }

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let names: Vec<CString> = categories
            .iter()
            .filter_map(|c| CString::new(*c).ok())
            .collect();
        let pointers: Vec<fmi2String> = names.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `pointers` holds `len` valid strings.
        unsafe {
            (self.api.set_debug_logging)(
                self.component,
                on as fmi2Boolean,
                pointers.len(),
                pointers.as_ptr(),
            )
        }
    }

    pub fn setup_experiment(&self, tolerance: Option<f64>, start: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe {
            (self.api.setup_experiment)(
                self.component,
                tolerance.is_some() as fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                FMI2_FALSE,
                0.0,
            )
        }
    }

    pub fn enter_initialization_mode(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.api.enter_initialization_mode)(self.component) }
    }

    pub fn exit_initialization_mode(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.api.exit_initialization_mode)(self.component) }
    }

    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.api.terminate)(self.component) }
    }

    pub fn reset(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.api.reset)(self.component) }
    }

    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold `len` elements.
        unsafe { (self.api.get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold `len` elements.
        unsafe { (self.api.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold `len` elements.
        unsafe {
            (self.api.get_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        }
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: both arrays hold `len` elements.
        unsafe { (self.api.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn do_step(&self, point: f64, h: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.api.do_step)(self.component, point, h, FMI2_TRUE) }
    }

    /// `fmi2GetFMUstate` into `*state` (a new one when NULL, else overwritten).
    pub fn get_fmu_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: a live component and a variable holding NULL or one of its FMU states.
        unsafe { (self.api.get_fmu_state)(self.component, state) }
    }

    pub fn set_fmu_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: a live component and one of its FMU states.
        unsafe { (self.api.set_fmu_state)(self.component, state) }
    }

    pub fn free_fmu_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: a live component and a variable holding NULL or one of its FMU states.
        unsafe { (self.api.free_fmu_state)(self.component, state) }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&self) -> (fmi2Status, f64) {
        let mut value = f64::NAN;
        // SAFETY: a live component and one writable f64.
        let status = unsafe {
            (self.api.get_real_status)(self.component, FMI2_LAST_SUCCESSFUL_TIME, &mut value)
        };
        (status, value)
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        // SAFETY: the component came from fmi2Instantiate and is not used again.
        unsafe { (self.api.free_instance)(self.component) }
    }
}

pub const OK: fmi2Status = Status::Ok as fmi2Status;
pub const DISCARD: fmi2Status = Status::Discard as fmi2Status;
pub const ERROR: fmi2Status = Status::Error as fmi2Status;

// ---------------------------------------------------------------------------------------
// What every model's tests and benchmark run
// ---------------------------------------------------------------------------------------

/// An initialized instance with `method` at relative tolerance `tolerance`, from the start
/// values, logging off.
pub fn initialized<M: Model>(api: Fmi2, method: Method, tolerance: f64) -> Slave {
    let slave = Slave::instantiate::<M>(api, false).expect("fmi2Instantiate refused");
    assert_eq!(slave.setup_experiment(Some(tolerance), 0.0), OK);
    assert_eq!(
        slave.set_integer(&[SOLVER_VALUE_REFERENCE], &[method.value()]),
        OK
    );
    assert_eq!(slave.enter_initialization_mode(), OK);
    assert_eq!(slave.exit_initialization_mode(), OK);
    slave
}

/// Steps every solver through communication steps of 1 ms, 0.1 s and 1 s (small steps, long
/// steps with several internal steps and rejections, inputs set between steps or not) and
/// asserts that no `fmi2DoStep` allocated. Panics with the method and time otherwise.
pub fn assert_do_step_allocates_nothing<M: Model>(api: Fmi2) {
    let ((), control) = allocations_during(|| drop(std::hint::black_box(Box::new(1u8))));
    assert_eq!(
        control, 1,
        "the counting allocator does not count: the test would prove nothing"
    );
    let inputs: Vec<u32> = M::DECLARATION
        .inputs
        .iter()
        .map(|u| u.value_reference)
        .collect();
    let starts: Vec<f64> = M::DECLARATION.inputs.iter().map(|u| u.start).collect();
    for method in Method::ALL {
        let slave = initialized::<M>(api, method, 1e-8);
        let mut time = 0.0;
        for (k, h) in std::iter::repeat_n(1e-3, 200)
            .chain(std::iter::repeat_n(0.1, 10))
            .chain([1.0])
            .enumerate()
        {
            if k % 2 == 0 {
                assert_eq!(slave.set_real(&inputs, &starts), OK);
            }
            let (status, allocations) = allocations_during(|| slave.do_step(time, h));
            assert_eq!(
                status,
                OK,
                "{method:?} at t = {time}: {:?}",
                slave.take_log()
            );
            assert_eq!(
                allocations, 0,
                "fmi2DoStep allocated {allocations} times with {method:?} at t = {time}, h = {h}"
            );
            time += h;
        }
    }
}

/// Saves an FMU state, then steps, saves into the same state and restores it again and
/// again, asserting that neither `fmi2GetFMUstate` on the reused state nor `fmi2SetFMUstate`
/// allocates, and that a restore continues bitwise as the first run did.
pub fn assert_reused_fmu_state_allocates_nothing<M: Model>(api: Fmi2) {
    let ((), control) = allocations_during(|| drop(std::hint::black_box(Box::new(1u8))));
    assert_eq!(control, 1, "the counting allocator does not count");
    const H: f64 = 1e-3;
    let outputs: Vec<u32> = M::DECLARATION
        .outputs
        .iter()
        .map(|o| o.value_reference)
        .chain(M::DECLARATION.states.iter().map(|s| s.value_reference))
        .collect();
    let slave = initialized::<M>(
        api,
        Method::DEFAULT,
        M::DECLARATION.default_experiment.tolerance,
    );
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(slave.get_fmu_state(&mut state), OK);
    let run = |from: usize| {
        let mut values = vec![0.0; outputs.len() * 10];
        for (k, chunk) in values.chunks_exact_mut(outputs.len()).enumerate() {
            let status = slave.do_step((from + k) as f64 * H, H);
            assert_eq!(status, OK, "{:?}", slave.take_log());
            assert_eq!(slave.get_real(&outputs, chunk), OK);
        }
        values.iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
    };
    run(0);
    let (status, allocations) = allocations_during(|| slave.get_fmu_state(&mut state));
    assert_eq!(
        (status, allocations),
        (OK, 0),
        "fmi2GetFMUstate on a reused state"
    );
    let first = run(10);
    for _ in 0..3 {
        let (status, allocations) = allocations_during(|| slave.set_fmu_state(state));
        assert_eq!((status, allocations), (OK, 0), "fmi2SetFMUstate");
        // Saved again at the restored point: the same state, overwritten in place.
        let (status, allocations) = allocations_during(|| slave.get_fmu_state(&mut state));
        assert_eq!(
            (status, allocations),
            (OK, 0),
            "fmi2GetFMUstate on a reused state"
        );
        assert_eq!(run(10), first, "a restored state continues bitwise");
    }
    assert_eq!(slave.free_fmu_state(&mut state), OK);
}

/// Prints, for each solver, the wall time of one `fmi2DoStep` at h = 1 ms over 10 s from the
/// start values, and the right-hand-side evaluations per step, as lines
/// `DO_STEP model solver tolerance ns_per_step evaluations_per_step` for `cargo xtask bench`.
pub fn print_do_step_timings<M: Model>(api: Fmi2) {
    const H: f64 = 1e-3;
    const STEPS: usize = 10_000;
    const REPEATS: usize = 5;
    // rk4 ignores the tolerance: one run at the fixed step's default.
    let runs: Vec<(Method, Option<f64>)> = [Method::Dopri5, Method::Dop853]
        .into_iter()
        .flat_map(|m| [1e-6, 1e-8, 1e-10].map(|tol| (m, Some(tol))))
        .chain([(Method::Rk4, None)])
        .collect();
    for (method, tolerance) in runs {
        let mut times = Vec::new();
        let mut evaluations = 0;
        for _ in 0..REPEATS {
            let slave = initialized::<M>(api, method, tolerance.unwrap_or(1e-6));
            let start = Instant::now();
            for k in 0..STEPS {
                assert_eq!(slave.do_step(k as f64 * H, H), OK, "{:?}", slave.take_log());
            }
            times.push(start.elapsed().as_nanos() as f64 / STEPS as f64);
            assert_eq!(slave.set_debug_logging(true, &["logEvents"]), OK);
            slave.terminate();
            evaluations = slave
                .take_log()
                .iter()
                .find_map(|line| evaluations_in(&line.message))
                .expect("fmi2Terminate logs the number of evaluations under logEvents");
        }
        times.sort_by(f64::total_cmp);
        let tolerance = tolerance.map_or("-".to_string(), |tol| format!("{tol:e}"));
        println!(
            "DO_STEP {} {} {tolerance} {:.0} {:.2}",
            M::DECLARATION.name,
            method.name(),
            times[REPEATS / 2],
            evaluations as f64 / STEPS as f64
        );
    }
}

/// What the FMU's own floating-point environment costs (`fmu_core::fenv`), as the line
/// `FENV model ns_per_step ns_per_switch`: one `fmi2DoStep` at h = 1 ms (default solver,
/// median of 5 runs of 10 s simulated) and, with the host's overflow, invalid and
/// division-by-zero traps enabled, what the FMU adds to each call: reading, replacing and
/// restoring MXCSR (a million times, averaged). With the host's environment the default one
/// only the read remains.
#[cfg(target_arch = "x86_64")]
pub fn print_environment_cost<M: Model>(api: Fmi2) {
    const H: f64 = 1e-3;
    const STEPS: usize = 10_000;
    const REPEATS: usize = 5;
    // MXCSR with overflow, invalid and division by zero unmasked (a host's feenableexcept).
    const TRAPPING: u32 = 0x1f80 & !((1 << 7) | (1 << 9) | (1 << 10));
    const DEFAULT: u32 = 0x1f80;
    let set_mxcsr = |value: u32| unsafe {
        std::arch::asm!("ldmxcsr [{}]", in(reg) &value, options(nostack, preserves_flags, readonly));
    };
    let mut times = Vec::new();
    for _ in 0..REPEATS {
        let slave = initialized::<M>(
            api,
            Method::DEFAULT,
            M::DECLARATION.default_experiment.tolerance,
        );
        let start = Instant::now();
        for k in 0..STEPS {
            assert_eq!(slave.do_step(k as f64 * H, H), OK, "{:?}", slave.take_log());
        }
        times.push(start.elapsed().as_nanos() as f64 / STEPS as f64);
    }
    times.sort_by(f64::total_cmp);
    const SWITCHES: usize = 1_000_000;
    set_mxcsr(TRAPPING);
    let start = Instant::now();
    for _ in 0..SWITCHES {
        drop(std::hint::black_box(fmu_core::fenv::FmuEnvironment::enter()));
    }
    let switch = start.elapsed().as_nanos() as f64 / SWITCHES as f64;
    set_mxcsr(DEFAULT);
    println!(
        "FENV {} {:.0} {switch:.1}",
        M::DECLARATION.name,
        times[REPEATS / 2]
    );
}

/// Elsewhere the FMU does not switch environments (`fmu_core::fenv`): nothing to measure.
#[cfg(not(target_arch = "x86_64"))]
pub fn print_environment_cost<M: Model>(_api: Fmi2) {}

/// The count in "... 1234 right-hand-side evaluations ..." of the terminate log line.
pub fn evaluations_in(message: &str) -> Option<u64> {
    let end = message.find(" right-hand-side evaluations")?;
    message[..end].rsplit(' ').next()?.parse().ok()
}

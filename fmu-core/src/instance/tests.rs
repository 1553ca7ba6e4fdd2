//! Unit tests of an instance through its safe interface, on the runtime's test model.

use std::ffi::CString;

use super::*;
use crate::c_types::fmi2EventInfo;
use crate::test_model::DrivenPendulum;

const U: u32 = 2;
const X1: u32 = 3;
const X2: u32 = 4;
const DER_X2: u32 = 6;
const Y1: u32 = 7;

/// A new instance of `M` for `interface`, without a host logger.
fn new_instance<M: Model>(interface: Interface) -> Instance<M> {
    let logger = Logger::new(
        None,
        std::ptr::null_mut(),
        CString::new("test").unwrap(),
        false,
    );
    Instance::new(logger, None)
        .for_interface(interface)
        .with_guid("{test-guid}")
}

fn instance(interface: Interface) -> Instance<DrivenPendulum> {
    new_instance(interface)
}

fn initialized(interface: Interface) -> Instance<DrivenPendulum> {
    let mut inst = instance(interface);
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[U, X1], &[0.4, 1.0]).unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

/// The log line of a refused call; fails the test when the call succeeded or says otherwise.
fn refused<T: std::fmt::Debug>(result: FmiResult<T>, reason: &str) -> String {
    let message = result.expect_err("the call must be refused").message;
    assert!(
        message.contains(reason),
        "{message:?} should say {reason:?}"
    );
    message
}

fn reals(inst: &mut Instance<DrivenPendulum>, vrs: &[u32]) -> Vec<u64> {
    let mut out = vec![0.0; vrs.len()];
    inst.get_real(vrs, &mut out).unwrap();
    out.iter().map(|v| v.to_bits()).collect()
}

fn steps(inst: &mut Instance<DrivenPendulum>, n: usize) -> Vec<u64> {
    let mut trace = Vec::new();
    for _ in 0..n {
        inst.do_step(inst.time, 0.05).unwrap();
        trace.extend(reals(inst, &[U, X1, X2, Y1]));
    }
    trace
}

/// The serialized form of an in-memory FMU state.
fn serialized(inst: &Instance<DrivenPendulum>, saved: &crate::fmu_state::InMemory) -> Vec<u8> {
    let mut bytes = vec![0; inst.serialized_fmu_state_size(&saved.payload)];
    inst.serialize_fmu_state(&saved.payload, &mut bytes);
    bytes
}

/// Deserializes `bytes` and restores them, as fmi2DeSerializeFMUstate + fmi2SetFMUstate do.
fn restore_serialized(
    inst: &mut Instance<DrivenPendulum>,
    function: &str,
    bytes: &[u8],
) -> FmiResult {
    let payload = inst.check_fmu_state(function, bytes)?.to_vec();
    let state = inst.fmu_state_of_payload(payload);
    inst.restore_fmu_state(function, &state)
}

#[test]
fn restoring_an_fmu_state_gives_a_bitwise_identical_continuation_here_and_in_another_instance() {
    let mut inst = initialized(Interface::CoSimulation);
    inst.set_real_input_derivatives(&[U], &[1], &[0.3]).unwrap();
    steps(&mut inst, 5);
    let mut saved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut saved);
    let first = steps(&mut inst, 20);

    inst.restore_fmu_state("test", &saved).unwrap();
    assert_eq!(steps(&mut inst, 20), first);

    let mut other = instance(Interface::CoSimulation);
    other.restore_fmu_state("test", &saved).unwrap();
    assert_eq!(other.state, InstanceState::StepComplete);
    assert_eq!(steps(&mut other, 20), first);

    // The same through the serialized bytes, into a third instance.
    let bytes = serialized(&inst, &saved);
    let mut third = instance(Interface::CoSimulation);
    restore_serialized(&mut third, "test", &bytes).unwrap();
    assert_eq!(steps(&mut third, 20), first);
}

#[test]
fn a_reused_in_memory_state_is_overwritten_in_place_and_restores_bitwise() {
    let mut inst = initialized(Interface::CoSimulation);
    let mut saved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut saved);
    let capacity = (saved.payload.as_ptr(), saved.payload.capacity());
    steps(&mut inst, 4);
    inst.save_fmu_state(&mut saved);
    let now = (saved.payload.as_ptr(), saved.payload.capacity());
    assert_eq!(now, capacity, "the buffer was reallocated");
    let again = saved.clone();
    let continued = steps(&mut inst, 10);
    inst.restore_fmu_state("test", &saved).unwrap();
    let mut resaved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut resaved);
    assert_eq!(resaved, again, "the restored instance saves the same bytes");
    assert_eq!(steps(&mut inst, 10), continued);
}

#[test]
fn an_in_memory_state_carries_no_header_and_its_serialized_form_a_checksum() {
    let mut inst = initialized(Interface::CoSimulation);
    let mut saved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut saved);
    let bytes = serialized(&inst, &saved);
    assert_eq!(&bytes[..8], b"FMURS\0ST");
    let payload = &saved.payload;
    assert_eq!(bytes.len(), 32 + "{test-guid}".len() + payload.len());
    assert_eq!(&bytes[bytes.len() - payload.len()..], payload.as_slice());
    assert_ne!(&payload[..8], b"FMURS\0ST");
}

#[test]
fn a_malformed_fmu_state_is_refused_and_changes_nothing() {
    let mut inst = initialized(Interface::CoSimulation);
    let mut saved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut saved);
    let bytes = serialized(&inst, &saved);
    steps(&mut inst, 3);
    let before = (inst.time, reals(&mut inst, &[U, X1, X2]), inst.state);
    let mut truncated = bytes.clone();
    truncated.pop();
    let message = refused(
        restore_serialized(&mut inst, "fmi2DeSerializeFMUstate", &truncated),
        "fmi2DeSerializeFMUstate: ",
    );
    assert!(message.ends_with("nothing was changed"), "{message}");
    let mut corrupted = bytes.clone();
    *corrupted.last_mut().unwrap() ^= 0x01;
    refused(
        restore_serialized(&mut inst, "test", &corrupted),
        "does not match its checksum",
    );
    // An in-memory payload cut short is refused too (its length is checked).
    let mut short = saved.clone();
    short.payload.truncate(short.payload.len() - 8);
    refused(
        inst.restore_fmu_state("test", &short),
        "an FMU state of this model has",
    );
    assert_eq!(
        (inst.time, reals(&mut inst, &[U, X1, X2]), inst.state),
        before
    );

    let mut other_model = instance(Interface::CoSimulation).with_guid("{another-model}");
    refused(
        restore_serialized(&mut other_model, "test", &bytes),
        "belongs to the model with GUID {test-guid}",
    );
}

#[test]
fn a_payload_with_a_value_its_rule_refuses_is_refused_although_its_checksum_holds() {
    let mut inst = initialized(Interface::CoSimulation);
    let mut saved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut saved);
    let saved = serialized(&inst, &saved);
    // The payload ends with the solver code, fixed_step and the integrator's fields.
    let mut integrator = crate::fmu_state::Measure::default();
    crate::solver::Integrator::new(&[1.0; 2]).fields(&mut integrator);
    let at = saved.len() - integrator.0 - 8;
    let mut forged = saved.clone();
    forged[at..at + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
    crate::fmu_state::finish(&mut forged);
    refused(
        restore_serialized(&mut inst, "test", &forged),
        "fixed_step = -1 is refused: it must be > 0",
    );
    // A parameter is checked against its own rule: k > 0 (the first payload real after the
    // header fields: mode 4 + state 4 + time 8 + tolerance 12 + start 8 + stop 12 bytes).
    let k_at = 32 + "{test-guid}".len() + 48;
    let mut forged = saved.clone();
    forged[k_at..k_at + 8].copy_from_slice(&0.0f64.to_le_bytes());
    crate::fmu_state::finish(&mut forged);
    refused(
        restore_serialized(&mut inst, "test", &forged),
        "k = 0 is refused: it must be > 0",
    );
    restore_serialized(&mut inst, "test", &saved).unwrap();
}

#[test]
fn an_fmu_state_of_one_interface_is_refused_by_an_instance_of_the_other() {
    let mut cs = initialized(Interface::CoSimulation);
    let mut saved = crate::fmu_state::InMemory::default();
    cs.save_fmu_state(&mut saved);
    let mut me = initialized(Interface::ModelExchange);
    refused(
        me.restore_fmu_state("test", &saved),
        "saved with fmuType = 1; this instance has fmuType = 0",
    );
    assert_eq!(me.state, InstanceState::EventMode);
}

#[test]
fn model_exchange_passes_event_mode_once_and_evaluates_the_states_it_is_given() {
    let mut me = initialized(Interface::ModelExchange);
    assert_eq!(me.state, InstanceState::EventMode);
    let mut info = fmi2EventInfo::default();
    me.new_discrete_states(&mut info).unwrap();
    assert_eq!(info, fmi2EventInfo::default());
    me.enter_continuous_time_mode().unwrap();
    me.set_time(0.5).unwrap();
    me.set_continuous_states(&[0.2, -0.7]).unwrap();
    let mut dx = [0.0; 2];
    me.get_derivatives(&mut dx).unwrap();
    let mut expected = [0.0; 2];
    DrivenPendulum::slice_derivatives(&[2.0, 0.3], &[0.4], &[0.2, -0.7], &mut expected);
    assert_eq!(dx, expected);
    let mut nominals = [0.0; 2];
    me.get_nominals_of_continuous_states(&mut nominals).unwrap();
    assert_eq!(nominals, [1.0, 2.0]);
    // Wrong sizes and non-finite states are refused, and the states stay.
    assert!(me.set_continuous_states(&[1.0]).is_err());
    assert!(me.set_continuous_states(&[1.0, f64::NAN]).is_err());
    assert!(me.get_event_indicators(1).is_err());
    me.get_event_indicators(0).unwrap();
    let mut x = [0.0; 2];
    me.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.2, -0.7]);
    // The input stays settable in continuous-time mode; parameters do not.
    me.set_real(&[U], &[1.0]).unwrap();
    assert!(me.set_real(&[0], &[3.0]).is_err());
}

#[test]
fn a_ramp_given_as_value_and_slope_matches_the_ramp_sampled_in_fine_steps() {
    let (slope, h, fine) = (2.0, 0.1, 200);
    let mut coarse = initialized(Interface::CoSimulation);
    coarse
        .set_real_input_derivatives(&[U], &[1], &[slope])
        .unwrap();
    let mut sampled = initialized(Interface::CoSimulation);
    let mut constant = initialized(Interface::CoSimulation);
    for _ in 0..10 {
        coarse.do_step(coarse.time, h).unwrap();
        constant.do_step(constant.time, h).unwrap();
    }
    for k in 0..10 * fine {
        // The input at the middle of each fine step: second-order accurate.
        let t = (k as f64 + 0.5) * h / fine as f64;
        sampled.set_real(&[U], &[0.4 + slope * t]).unwrap();
        sampled.do_step(sampled.time, h / fine as f64).unwrap();
    }
    let (x_coarse, x_sampled, x_constant) = (
        coarse.values.states.clone(),
        sampled.values.states.clone(),
        constant.values.states.clone(),
    );
    let error = (x_coarse[0] - x_sampled[0])
        .abs()
        .max((x_coarse[1] - x_sampled[1]).abs());
    let without_slope = (x_constant[0] - x_sampled[0]).abs();
    assert!(error < 1e-6, "ramp error {error}");
    assert!(
        without_slope > 0.1,
        "the slope must matter: {without_slope}"
    );
    assert!((coarse.values.inputs[0] - (0.4 + slope * 1.0)).abs() < 1e-12);
}

#[test]
fn directional_derivative_arguments_are_all_checked_before_any_is_used() {
    let mut inst = initialized(Interface::CoSimulation);
    let mut out = [7.0];
    refused(
        inst.get_directional_derivative(&[DER_X2], &[Y1], &[1.0], &mut out),
        "is not a known",
    );
    refused(
        inst.get_directional_derivative(&[U], &[X1], &[1.0], &mut out),
        "is not an unknown",
    );
    refused(
        inst.get_directional_derivative(&[DER_X2], &[X1], &[f64::INFINITY], &mut out),
        "must be finite",
    );
    assert_eq!(out, [7.0]);
    // d der(x2) / d x1 = -k cos(x1) at x1 = 1.
    let mut two = [0.0; 2];
    inst.get_directional_derivative(&[DER_X2, X1], &[X1], &[1.0], &mut two)
        .unwrap();
    assert_eq!(two, [-2.0 * 1.0f64.cos(), 1.0]);
}

#[test]
fn input_and_output_derivative_orders_beyond_two_are_refused() {
    let mut inst = initialized(Interface::CoSimulation);
    assert!(inst.set_real_input_derivatives(&[U], &[3], &[1.0]).is_err());
    assert!(inst.set_real_input_derivatives(&[U], &[0], &[1.0]).is_err());
    assert!(inst
        .set_real_input_derivatives(&[X1], &[1], &[1.0])
        .is_err());
    let mut out = [0.0];
    assert!(inst
        .get_real_output_derivatives(&[Y1], &[3], &mut out)
        .is_err());
    assert!(inst
        .get_real_output_derivatives(&[U], &[1], &mut out)
        .is_err());
    inst.get_real_output_derivatives(&[X1], &[1], &mut out)
        .unwrap();
    assert_eq!(out, [inst.values.derivatives[0]]);
}

#[test]
fn stepping_derivative_queries_and_fmu_states_allocate_nothing_once_set_up() {
    use crate::test_model::allocations_during;
    // The counter sees allocations at all:
    assert_eq!(
        allocations_during(|| drop(std::hint::black_box(vec![0u8; 8]))),
        1
    );
    let mut cs = initialized(Interface::CoSimulation);
    cs.set_real_input_derivatives(&[U, U], &[1, 2], &[0.3, -0.1])
        .unwrap();
    let mut saved = crate::fmu_state::InMemory::default();
    cs.save_fmu_state(&mut saved); // sizes the buffer once
    let mut out = [0.0; 2];
    // The dual numbers' work arrays are allocated by the first call that needs them.
    let first = allocations_during(|| {
        cs.get_directional_derivative(&[DER_X2], &[X1], &[1.0], &mut out[..1])
            .unwrap();
    });
    assert!(
        first > 0,
        "the first derivative query sizes the work arrays"
    );
    let allocations = allocations_during(|| {
        for _ in 0..10 {
            cs.do_step(cs.time, 0.05).unwrap();
        }
        cs.get_directional_derivative(&[DER_X2, Y1], &[X1, U], &[1.0, 0.5], &mut out)
            .unwrap();
        cs.get_real_output_derivatives(&[Y1, X2], &[2, 1], &mut out)
            .unwrap();
        cs.save_fmu_state(&mut saved);
        cs.restore_fmu_state("test", &saved).unwrap();
    });
    assert_eq!(allocations, 0, "Co-Simulation calls allocated");

    let mut me = initialized(Interface::ModelExchange);
    me.enter_continuous_time_mode().unwrap();
    let mut dx = [0.0; 2];
    me.get_directional_derivative(&[DER_X2], &[X2], &[1.0], &mut dx[..1])
        .unwrap();
    let allocations = allocations_during(|| {
        me.set_time(0.1).unwrap();
        me.set_continuous_states(&[0.3, 0.2]).unwrap();
        me.get_derivatives(&mut dx).unwrap();
        me.get_directional_derivative(&[DER_X2], &[X2], &[1.0], &mut dx[..1])
            .unwrap();
    });
    assert_eq!(allocations, 0, "Model Exchange calls allocated");
}

/// Calculated states and exact outputs, on the runtime's toy model.
mod calculated_and_exact {
    use super::*;
    use crate::test_model::Toy;

    fn toy() -> Instance<Toy> {
        new_instance(Interface::CoSimulation)
    }

    const X1: u32 = 5;
    const Y0: u32 = 7;
    const Y1: u32 = 8;

    fn get(instance: &mut Instance<Toy>, vr: u32) -> f64 {
        let mut value = [0.0];
        instance.get_real(&[vr], &mut value).unwrap();
        value[0]
    }

    #[test]
    fn calculated_state_follows_the_exact_output_set_in_initialization_mode() {
        let mut toy = toy();
        // Tight enough for the comparison with the exact solution below.
        toy.setup_experiment(Some(1e-12), 0.0, None).unwrap();
        toy.enter_initialization_mode().unwrap();
        assert_eq!(get(&mut toy, X1), 0.25); // from the start value y0 = 0.5
        toy.set_real(&[Y0], &[3.0]).unwrap();
        assert_eq!(get(&mut toy, Y0), 3.0, "an exact output reads back as set");
        assert_eq!(get(&mut toy, X1), 1.5);
        assert_eq!(get(&mut toy, Y1), 2.5);
        toy.exit_initialization_mode().unwrap();
        assert_eq!(
            get(&mut toy, Y0),
            3.0,
            "computed from x1 once initialization ends"
        );
        toy.do_step(0.0, 0.5).unwrap();
        let expected = 1.5 * 1.0f64.exp(); // x1' = 2 x1 for 0.5 s
        assert!((get(&mut toy, X1) - expected).abs() < 1e-9);
        assert!((get(&mut toy, Y0) - 2.0 * expected).abs() < 1e-9);
    }

    #[test]
    fn calculated_state_and_exact_output_after_initialization_cannot_be_set() {
        let mut toy = toy();
        let refused = toy.set_real(&[X1], &[1.0]).unwrap_err();
        assert!(
            refused
                .message
                .contains("x1 (value reference 5) is calculated"),
            "{}",
            refused.message
        );
        toy.enter_initialization_mode().unwrap();
        toy.exit_initialization_mode().unwrap();
        let refused = toy.set_real(&[Y0], &[1.0]).unwrap_err();
        assert!(
            refused.message.contains(
                "an output with initial=\"exact\"; it can be set before initialization ends"
            ),
            "{}",
            refused.message
        );
        assert_eq!(get(&mut toy, Y0), 0.5, "nothing half-applied");
    }

    #[test]
    fn reset_restores_the_start_value_of_an_exact_output() {
        let mut toy = toy();
        toy.enter_initialization_mode().unwrap();
        toy.set_real(&[Y0], &[3.0]).unwrap();
        toy.exit_initialization_mode().unwrap();
        toy.reset().unwrap();
        toy.enter_initialization_mode().unwrap();
        assert_eq!(get(&mut toy, Y0), 0.5);
        assert_eq!(get(&mut toy, X1), 0.25);
    }

    #[test]
    fn before_initialization_ends_directional_derivatives_go_through_the_calculated_states() {
        const DER_X1: u32 = 6;
        let mut toy = toy();
        toy.enter_initialization_mode().unwrap();
        // x1 = y0 / 2, x1' = a x1 = a y0 / 2 with a = 2, y1 = x0 + x1.
        let mut out = [0.0; 3];
        toy.get_directional_derivative(&[X1, DER_X1, Y1], &[Y0], &[1.0], &mut out)
            .unwrap();
        assert_eq!(out, [0.5, 1.0, 0.5]);
        // A calculated state is no known of initialization.
        let refused = toy
            .get_directional_derivative(&[Y1], &[X1], &[1.0], &mut out[..1])
            .unwrap_err();
        assert!(
            refused.message.contains("x1) is not a known"),
            "{}",
            refused.message
        );
        toy.exit_initialization_mode().unwrap();
        // Once it runs, the states are the knowns and the exact output is computed.
        toy.get_directional_derivative(&[Y0, DER_X1], &[X1], &[1.0], &mut out[..2])
            .unwrap();
        assert_eq!(out[..2], [2.0, 2.0]);
        let refused = toy
            .get_directional_derivative(&[Y1], &[Y0], &[1.0], &mut out[..1])
            .unwrap_err();
        assert!(
            refused.message.contains("y0) is not a known"),
            "{}",
            refused.message
        );
    }

    #[test]
    fn an_fmu_state_saved_in_initialization_mode_keeps_the_exact_output_the_host_set() {
        let mut toy = toy();
        toy.enter_initialization_mode().unwrap();
        toy.set_real(&[Y0], &[3.0]).unwrap();
        let mut saved = crate::fmu_state::InMemory::default();
        toy.save_fmu_state(&mut saved);
        toy.set_real(&[Y0], &[5.0]).unwrap();
        toy.restore_fmu_state("test", &saved).unwrap();
        assert_eq!(get(&mut toy, Y0), 3.0);
        assert_eq!(get(&mut toy, X1), 1.5);
    }
}

/// What an instance holds inline (without its heap arrays, which the model's dimensions
/// size): the same for every model. A bound, so that a field that grows the instance of every
/// model (a table copied into each, an inline buffer) is noticed; `cargo xtask bench` prints
/// the resident memory per instance.
#[test]
fn an_instance_holds_at_most_1_kib_inline() {
    let size = std::mem::size_of::<Instance<DrivenPendulum>>();
    assert!(size <= 1024, "Instance is {size} bytes");
    eprintln!("Instance: {size} bytes");
    assert_eq!(
        size,
        std::mem::size_of::<Instance<crate::test_model::Toy>>()
    );
}

/// `n` steps of 1 ms: the trace of the states and the evaluations they took.
fn short_steps(inst: &mut Instance<DrivenPendulum>, n: usize) -> (Vec<u64>, u64) {
    let before = inst.integrator.statistics().evaluations;
    let mut trace = Vec::new();
    for _ in 0..n {
        inst.do_step(inst.time, 1e-3).unwrap();
        trace.extend(reals(inst, &[X1, X2, Y1]));
    }
    (trace, inst.integrator.statistics().evaluations - before)
}

#[test]
fn an_fmu_state_taken_inside_a_held_step_continues_bitwise_and_carries_its_polynomial() {
    let mut inst = initialized(Interface::CoSimulation);
    short_steps(&mut inst, 7);
    // The integrator's step ends past the current point: the state carries the polynomial.
    assert!(inst.integrator.derivative_at(inst.time).is_none());
    let mut saved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut saved);
    let (first, work) = short_steps(&mut inst, 300);
    assert!(
        work < 100,
        "held steps answer most points: {work} evaluations"
    );

    inst.restore_fmu_state("test", &saved).unwrap();
    assert_eq!(short_steps(&mut inst, 300), (first.clone(), work));
    let mut other = instance(Interface::CoSimulation);
    other.restore_fmu_state("test", &saved).unwrap();
    assert_eq!(short_steps(&mut other, 300), (first, work));
}

#[test]
fn setting_a_value_to_what_it_is_restarts_nothing_and_a_change_restarts_where_the_host_is() {
    let mut plain = initialized(Interface::CoSimulation);
    let (trace, work) = short_steps(&mut plain, 200);
    let mut setting = initialized(Interface::CoSimulation);
    let mut same = (Vec::new(), 0);
    for _ in 0..200 {
        setting.set_real(&[U], &[0.4]).unwrap();
        setting
            .set_real_input_derivatives(&[U], &[1], &[0.0])
            .unwrap();
        let (t, w) = short_steps(&mut setting, 1);
        same.0.extend(t);
        same.1 += w;
    }
    assert_eq!(same, (trace, work), "unchanged values change nothing");

    // A new input inside a held step: the run goes on from the point the host is at, as
    // an integrator that starts there afresh with the proposed step size would.
    let mut inst = initialized(Interface::CoSimulation);
    short_steps(&mut inst, 7);
    assert!(inst.integrator.derivative_at(inst.time).is_none());
    let mut saved = crate::fmu_state::InMemory::default();
    inst.save_fmu_state(&mut saved);
    inst.set_real(&[U], &[-0.9]).unwrap();
    let (changed, _) = short_steps(&mut inst, 100);
    let mut fresh = instance(Interface::CoSimulation);
    fresh.restore_fmu_state("test", &saved).unwrap();
    let (at, states) = (fresh.time, fresh.values.states.clone());
    let carried = fresh.integrator.carried();
    let nominals: Vec<f64> = <DrivenPendulum as crate::model::Variables>::DECLARATION
        .states
        .iter()
        .map(|s| s.nominal)
        .collect();
    // The model's table of nominals is the declaration's.
    let table = <DrivenPendulum as crate::model::Variables>::NOMINALS;
    assert_eq!(table, nominals);
    fresh.integrator = crate::solver::Integrator::new(table);
    fresh.integrator.restore(carried);
    fresh.values.inputs[0] = -0.9;
    assert_eq!((fresh.time, &fresh.values.states), (at, &states));
    assert_eq!(short_steps(&mut fresh, 100).0, changed);
    // ... and not as the held step would have gone on.
    fresh.restore_fmu_state("test", &saved).unwrap();
    assert_ne!(short_steps(&mut fresh, 100).0, changed);
}

#[test]
fn a_step_never_ends_past_a_defined_stop_time() {
    let mut inst = instance(Interface::CoSimulation);
    inst.setup_experiment(None, 0.0, Some(0.0105)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut last = 0.0f64;
    for k in 0..10 {
        inst.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        last = last.max(inst.integrator.point.at);
    }
    assert!(last <= 0.0105, "{last}");
    inst.do_step(0.01, 0.0005).unwrap();
    // The last step landed on the stop time: the point is the integrator's own, exactly.
    assert_eq!(inst.integrator.point.at, 0.0105);
    assert!(inst.integrator.derivative_at(0.0105).is_some());
}

/// fmi2GetReal's fast path ([`Instance::read_reals`]) reads what the full getter reads, or
/// declines: before the values are computed, for a value reference not in the lookup table
/// (the runtime's parameters, unknown ones) and for a value that is not finite.
#[test]
fn the_getters_fast_path_reads_what_the_full_getter_reads_or_declines() {
    let decl = &<DrivenPendulum as crate::model::Variables>::DECLARATION;
    let model_reals: Vec<u32> = Variable::all(decl)
        .filter(|v| v.is_real() && !v.is_runtime())
        .map(|v| v.value_reference)
        .collect();
    let inst = instance(Interface::CoSimulation);
    let mut fast = vec![0.0; model_reals.len()];
    assert!(
        !inst.read_reals(&model_reals, &mut fast),
        "not computed yet"
    );
    let mut inst = initialized(Interface::CoSimulation);
    // A 1 ms step inside a held step leaves the derivatives to be computed when read.
    short_steps(&mut inst, 3);
    inst.do_step(inst.time, 1e-3).unwrap();
    assert!(
        !inst.read_reals(&[DER_X2], &mut fast[..1]),
        "derivatives not computed"
    );
    let full = reals(&mut inst, &model_reals);
    assert!(inst.read_reals(&model_reals, &mut fast));
    let fast: Vec<u64> = fast.iter().map(|v| v.to_bits()).collect();
    assert_eq!(fast, full);
    assert!(inst.read_reals(&[], &mut []));
    let fixed_step = Variable::all(decl)
        .find(|v| v.is_real() && v.is_runtime())
        .expect("the runtime's fixed_step")
        .value_reference;
    let mut one = [0.0];
    assert!(
        !inst.read_reals(&[fixed_step], &mut one),
        "runtime parameter"
    );
    assert!(!inst.read_reals(&[999], &mut one), "no variable");
    // After a step that lands (an input changed), what the step computed is read at once,
    // the derivatives, which the integrator does not know there, when computed.
    inst.set_real(&[U], &[0.5]).unwrap();
    inst.do_step(inst.time, 1e-3).unwrap();
    let not_derivatives = [0, 1, U, X1, X2, Y1, Y1 + 1];
    let mut fast = [0.0; 7];
    assert!(inst.read_reals(&not_derivatives, &mut fast), "after a step");
    let mut two = [0.0; 2];
    assert!(
        !inst.read_reals(&[X1, DER_X2], &mut two),
        "{:?}",
        inst.computed
    );
    assert_eq!(
        fast.map(f64::to_bits).to_vec(),
        reals(&mut inst, &not_derivatives)
    );
    assert!(
        inst.read_reals(&[X1, DER_X2], &mut two),
        "computed when read"
    );
    // y1 = x1^2 x2 + u^3 overflows: the full getter discards it, the fast path reads no
    // value, not even a finite one.
    inst.set_real(&[U], &[1e103]).unwrap();
    refused(inst.get_real(&[Y1], &mut one), "is not finite");
    assert!(!inst.read_reals(&[Y1], &mut one), "not finite");
    assert!(
        !inst.read_reals(&[X1], &mut one),
        "another value not finite"
    );
}

/// The driven pendulum with its outputs as one FMI 3.0 array, `y` (`y1`, `y2`).
struct WithArrays;

impl crate::model::Variables for WithArrays {
    const DECLARATION: ModelDeclaration = ModelDeclaration {
        arrays: &[crate::declaration::Array::new("y", "y1", &[2], "")],
        ..<DrivenPendulum as crate::model::Variables>::DECLARATION
    };
    const NOMINALS: &'static [f64] = <DrivenPendulum as crate::model::Variables>::NOMINALS;
    type Parameters<T: Copy> = <DrivenPendulum as crate::model::Variables>::Parameters<T>;
    type Inputs<T: Copy> = <DrivenPendulum as crate::model::Variables>::Inputs<T>;
    type States<T: Copy> = <DrivenPendulum as crate::model::Variables>::States<T>;
    type Outputs<T: Copy> = <DrivenPendulum as crate::model::Variables>::Outputs<T>;
}

impl Model for WithArrays {
    fn derivatives<T: crate::model::Differentiable>(
        p: &Self::Parameters<T>,
        u: &Self::Inputs<T>,
        x: &Self::States<T>,
        dx: &mut Self::States<T>,
    ) {
        DrivenPendulum::derivatives(p, u, x, dx)
    }

    fn outputs<T: crate::model::Scalar>(
        p: &Self::Parameters<T>,
        u: &Self::Inputs<T>,
        x: &Self::States<T>,
        y: &mut Self::Outputs<T>,
    ) {
        DrivenPendulum::outputs(p, u, x, y)
    }
}

/// fmi3GetFloat64's fast path ([`Instance::read_elements`]) reads what the full getter reads
/// for FMI 3.0's value references, an array's standing for its elements, or declines: another
/// element of an array, a count that is not the elements', `time`, the runtime's parameters,
/// values not computed, a value that is not finite.
#[test]
fn the_fmi3_getters_fast_path_reads_arrays_as_the_full_getter_does_or_declines() {
    let decl = &<WithArrays as crate::model::Variables>::DECLARATION;
    decl.check().unwrap();
    let mut inst = new_instance::<WithArrays>(Interface::CoSimulation).for_standard(Standard::Fmi3);
    let mut out = vec![0.0; 9];
    assert!(
        !inst.read_elements(&[Y1], &mut out[..1]),
        "not computed yet"
    );
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    for _ in 0..3 {
        inst.do_step(inst.time, 0.05).unwrap();
    }
    // The FMI 3.0 variables: the array y (7), the scalars k, c, u, x1, x2, der(x1),
    // der(x2); in any order, repeated.
    let cases: [&[u32]; 5] = [
        &[0, 1, U, X1, X2, 5, DER_X2, Y1],
        &[Y1],
        &[Y1, X1, 0, Y1],
        &[DER_X2, 5],
        &[],
    ];
    for vrs in cases {
        let scalars = crate::arrays::element_references(decl, "f", vrs, ("n", 0))
            .err()
            .map(|_| {
                let n = vrs.iter().map(|&vr| crate::arrays::len_of(decl, vr)).sum();
                crate::arrays::element_references(decl, "f", vrs, ("n", n)).unwrap()
            })
            .unwrap_or_default()
            .into_owned();
        let mut full = vec![0.0; scalars.len()];
        inst.get_real(&scalars, &mut full).unwrap();
        let mut fast = vec![f64::NAN; scalars.len()];
        assert!(inst.read_elements(vrs, &mut fast), "{vrs:?}");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&fast), bits(&full), "{vrs:?} as {scalars:?}");
        // One value more or less than the elements: the full call refuses the count.
        let mut wrong = vec![0.0; scalars.len() + 1];
        assert!(!inst.read_elements(vrs, &mut wrong), "{vrs:?} count + 1");
        if !scalars.is_empty() {
            assert!(!inst.read_elements(vrs, &mut wrong[..scalars.len() - 1]));
        }
    }
    let (mut one, mut two) = ([0.0], [0.0; 2]);
    assert!(
        !inst.read_elements(&[8], &mut one),
        "y2 is y[2]: not an FMI 3.0 variable"
    );
    let time = crate::description::TIME_VALUE_REFERENCE;
    assert!(!inst.read_elements(&[time], &mut one), "time");
    assert!(!inst.read_elements(&[999], &mut one), "no variable");
    inst.set_real(&[U], &[1e103]).unwrap();
    refused(inst.get_real(&[Y1, 8], &mut two), "is not finite");
    assert!(!inst.read_elements(&[Y1], &mut two), "y[1] not finite");
    // Without arrays (FMI 2.0's model), every value reference is one value.
    let mut plain = initialized(Interface::CoSimulation).for_standard(Standard::Fmi3);
    assert!(plain.read_elements(&[X2, X1], &mut two));
    assert_eq!(two.map(f64::to_bits).to_vec(), reals(&mut plain, &[X2, X1]));
}

/// The fast paths check the call sequence by a table fixed at instantiation
/// ([`fast_states`]): it agrees with the call-sequence tables of both standards for every
/// interface and state (the setter's also with where inputs may be set: the full setter
/// accepts an input there), and refuses the other standard's functions.
#[test]
fn the_fast_paths_state_check_is_the_call_sequence_tables() {
    use crate::call_sequence::Function as Fmi2;
    use crate::call_sequence_fmi3::Function as Fmi3;
    for standard in [Standard::Fmi2, Standard::Fmi3] {
        for interface in [Interface::ModelExchange, Interface::CoSimulation] {
            let mut inst = instance(interface).for_standard(standard);
            for state in InstanceState::ALL {
                inst.state = state;
                let allows = |mask: u16| mask & state.bit() != 0;
                let writes = may_set(Causality::Input, state);
                let expected = [
                    (
                        FastPath::Read,
                        Standard::Fmi2,
                        allows(Fmi2::GetReal.allowed_mask(interface)),
                    ),
                    (
                        FastPath::Read,
                        Standard::Fmi3,
                        allows(Fmi3::GetFloat64.allowed_mask(interface)),
                    ),
                    (
                        FastPath::WriteInputs,
                        Standard::Fmi2,
                        allows(Fmi2::SetReal.allowed_mask(interface)) && writes,
                    ),
                    (
                        FastPath::WriteInputs,
                        Standard::Fmi3,
                        allows(Fmi3::SetFloat64.allowed_mask(interface)) && writes,
                    ),
                ];
                for (what, of, allowed) in expected {
                    let case =
                        format!("{what:?} of {of:?} on {standard:?} {interface:?} {state:?}");
                    let fast = inst.fast_path_allowed(what, of);
                    assert_eq!(fast, of == standard && allowed, "{case}");
                    if fast && what == FastPath::WriteInputs {
                        inst.set_real(&[U], &[0.25]).unwrap();
                    }
                }
            }
        }
    }
}

/// fmi2SetReal's fast path ([`Instance::write_inputs`]) writes what the full setter writes,
/// and starts the integration afresh exactly when it does (a value set to what it is changes
/// nothing), or declines with nothing written: anything but inputs, a value against its
/// rule, one bad value among good ones (all or nothing).
#[test]
fn the_setters_fast_path_writes_what_the_full_setter_writes_or_declines() {
    let mut fast = initialized(Interface::CoSimulation);
    let mut full = initialized(Interface::CoSimulation);
    for k in 0..7 {
        // Inputs that change, then stay (k = 3, 4), then change again, and the same value
        // after another one in one call (k = 6: it changed, and changed back).
        let (vrs, values): (&[u32], &[f64]) = match k {
            0..=5 => (&[U], &[[0.1, -0.3, 2.0, 2.0, 2.0, 0.0][k]]),
            _ => (&[U, U], &[1.0, 0.0]),
        };
        assert!(fast.write_inputs(vrs, values));
        full.set_real(vrs, values).unwrap();
        assert_eq!(fast.computed, full.computed, "step {k}");
        assert_eq!(
            fast.computed != Computed::Stale,
            k == 3 || k == 4,
            "step {k}"
        );
        assert_eq!(fast.integrator.lands(), full.integrator.lands(), "step {k}");
        assert_eq!(
            reals(&mut fast, &[U, X1, X2, Y1]),
            reals(&mut full, &[U, X1, X2, Y1])
        );
        fast.do_step(fast.time, 1e-3).unwrap();
        full.do_step(full.time, 1e-3).unwrap();
        assert_eq!(
            reals(&mut fast, &[X1, X2, Y1]),
            reals(&mut full, &[X1, X2, Y1]),
            "step {k}"
        );
    }
    let before = reals(&mut fast, &[0, 1, U, X1]);
    for (vrs, values, why) in [
        (&[0][..], &[3.0][..], "a parameter"),
        (&[X1], &[0.1], "a state"),
        (&[U, 0], &[0.5, 3.0], "an input and a parameter"),
        (&[U], &[f64::NAN], "not finite"),
        (&[U, U], &[0.5, f64::INFINITY], "one value not finite"),
        (&[999], &[0.0], "no variable"),
        (
            &[crate::solver::settings::FIXED_STEP_VALUE_REFERENCE],
            &[0.01],
            "the runtime's parameter",
        ),
    ] {
        assert!(!fast.write_inputs(vrs, values), "{why}");
        assert_eq!(
            reals(&mut fast, &[0, 1, U, X1]),
            before,
            "{why}: nothing written"
        );
    }
}

/// A step that the integrator gives up on part of the way (more internal steps than it
/// takes), and one whose input overflows its first stage: FMI 2.0 keeps the last accepted
/// point and refuses further steps (stepFailed); FMI 3.0 is back where the step started,
/// bitwise, in Step Mode, and steps on as an instance that never tried.
#[test]
fn a_discarded_step_leaves_fmi2_in_step_failed_and_fmi3_as_before_the_call() {
    // Undamped, the pendulum swings for ever: 100 000 internal steps reach some 1000 s.
    let long = 1e7;
    let undamped = |standard| {
        let mut inst = instance(Interface::CoSimulation).for_standard(standard);
        inst.set_real(&[1], &[0.0]).unwrap(); // c
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.set_real(&[U, X1], &[0.4, 1.0]).unwrap();
        inst.exit_initialization_mode().unwrap();
        steps(&mut inst, 3);
        inst
    };
    for standard in [Standard::Fmi2, Standard::Fmi3] {
        let mut inst = undamped(standard);
        let (point, before) = (inst.time, reals(&mut inst, &[U, X1, X2, Y1]));
        refused(inst.do_step(point, long), "internal steps were needed");
        let after = reals(&mut inst, &[U, X1, X2, Y1]);
        match standard {
            Standard::Fmi2 => {
                assert_eq!(inst.state, InstanceState::StepFailed);
                assert!(inst.time > point + 1.0, "{}", inst.time);
                assert_ne!(after, before);
            }
            Standard::Fmi3 => {
                assert_eq!(inst.state, InstanceState::StepComplete);
                assert_eq!((inst.time, after), (point, before));
                // Inputs that overflow: the same, and a step after it goes on as one after
                // an input changed and changed back.
                inst.set_real(&[U], &[1e308]).unwrap();
                refused(inst.do_step(point, 0.05), "is not finite");
                assert_eq!(
                    (inst.state, inst.time),
                    (InstanceState::StepComplete, point)
                );
                inst.set_real(&[U], &[0.4]).unwrap();
                let mut never = undamped(standard);
                never.set_real(&[U], &[7.0]).unwrap();
                never.set_real(&[U], &[0.4]).unwrap();
                assert_eq!(steps(&mut inst, 5), steps(&mut never, 5));
            }
        }
    }
}

/// fmi3SetFloat64's fast path ([`Instance::write_elements`]) writes what the full setter
/// writes for FMI 3.0's value references, an array's standing for its elements (bitwise, and
/// restarting exactly where it restarts), or declines with nothing written where the full
/// call refuses: another element of an array, a count that is not the elements', a value
/// against its rule, a parameter, a state, `time`, no variable.
#[test]
fn the_fmi3_setters_fast_path_writes_arrays_as_the_full_setter_does_or_declines() {
    use crate::test_model::TwoInputs;
    const U: u32 = 1; // the array u: u1 (1), u2 (2)
    let decl = &<TwoInputs as crate::model::Variables>::DECLARATION;
    decl.check().unwrap();
    let start = || {
        let mut inst =
            new_instance::<TwoInputs>(Interface::CoSimulation).for_standard(Standard::Fmi3);
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        inst
    };
    // The full call: the elements of FMI 3.0's value references, then the FMI 2.0 setter.
    let full_set = |inst: &mut Instance<TwoInputs>, vrs: &[u32], values: &[f64]| {
        let count = ("nValues", values.len());
        let scalars = crate::arrays::element_references(decl, "fmi3SetFloat64", vrs, count)?;
        if scalars.contains(&crate::description::TIME_VALUE_REFERENCE) {
            return Err(FmiError::error("time"));
        }
        inst.set_real(&scalars, values)
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (mut fast, mut full) = (start(), start());
    let values = [
        [0.5, 1.0],
        [0.5, 1.0],
        [-2.0, 0.0],
        [-2.0, 0.25],
        [-2.0, 0.25],
    ];
    for (k, values) in values.iter().enumerate() {
        // The array, then (k = 4) the same values as two scalars of FMI 2.0's numbering.
        let vrs: &[u32] = if k < 4 { &[U] } else { &[] };
        let fast_written = if k < 4 {
            fast.write_elements(vrs, values)
        } else {
            fast.write_inputs(&[1, 2], values)
        };
        assert!(fast_written, "step {k}");
        full_set(&mut full, &[U], values).unwrap();
        assert_eq!(fast.computed, full.computed, "step {k}");
        assert_eq!(
            fast.computed != Computed::Stale,
            k == 1 || k == 4,
            "step {k}: restarts"
        );
        assert_eq!(fast.integrator.lands(), full.integrator.lands(), "step {k}");
        assert_eq!(bits(&fast.values.inputs), bits(values), "step {k}");
        assert_eq!(bits(&fast.values.inputs), bits(&full.values.inputs));
        fast.do_step(fast.time, 1e-3).unwrap();
        full.do_step(full.time, 1e-3).unwrap();
        assert_eq!(bits(&fast.values.states), bits(&full.values.states));
    }
    let time = crate::description::TIME_VALUE_REFERENCE;
    let before = fast.values.clone();
    for (vrs, values, why) in [
        (&[2][..], &[1.0][..], "u2 is u[2]: not an FMI 3.0 variable"),
        (&[U], &[1.0], "one value for two elements"),
        (&[U], &[1.0, 2.0, 3.0], "three values for two elements"),
        (&[U], &[1.0, -1.0], "u2 must be >= 0"),
        (&[U], &[f64::NAN, 1.0], "not finite"),
        (&[0, U], &[2.0, 1.0, 1.0], "a parameter"),
        (&[3], &[0.1], "a state"),
        (&[U, time], &[1.0, 1.0, 0.0], "time"),
        (&[999], &[0.0], "no variable"),
    ] {
        assert!(!fast.write_elements(vrs, values), "{why}");
        assert_eq!(fast.values, before, "{why}: nothing written");
        assert!(full_set(&mut fast, vrs, values).is_err(), "{why}: refused");
        assert_eq!(fast.values, before, "{why}: nothing written");
    }
}

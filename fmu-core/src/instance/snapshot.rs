//! FMU states of an instance: what they hold ([`Instance::fmu_state_fields`], the one list)
//! and saving and restoring them in the layout of [`crate::fmu_state`].

use super::{FmiError, FmiResult, Instance};
use crate::c_types::{Status, FMI2_CO_SIMULATION, FMI2_MODEL_EXCHANGE};
use crate::call_sequence::{InstanceState, Interface};
use crate::fmu_state::{self, Fields, InMemory, Measure, OwnReader, Reader};
use crate::model::Model;
use crate::solver::settings::{FIXED_STEP, SOLVER};
use crate::solver::Method;

impl<M: Model> Instance<M> {
    /// Everything that determines the instance's future, in the order of the payload: the
    /// place in the call sequence, time, experiment, the values set by the host (parameters,
    /// inputs and their derivatives, states, and the outputs with `initial="exact"`, which
    /// hold the host's values until initialization ends). Derivatives and the other outputs
    /// are recomputed from these, bitwise the same; logging settings and the resource
    /// location belong to the instance, not to its state.
    ///
    /// A new field is one line here (and a bump of [`fmu_state::FORMAT_VERSION`]).
    fn fmu_state_fields(&mut self, f: &mut impl Fields) {
        let decl = &M::DECLARATION;
        f.matching("fmuType", fmu_type(self.interface));
        f.member("state", &mut self.state, &InstanceState::ALL);
        f.real("time", &mut self.time);
        f.optional_real("tolerance", &mut self.experiment.tolerance);
        f.real("startTime", &mut self.experiment.start_time);
        f.optional_real("stopTime", &mut self.experiment.stop_time);
        for (values, declared) in [
            (&mut self.values.parameters, decl.parameters),
            (&mut self.values.inputs, decl.inputs),
        ] {
            f.ruled_reals(values, &|i| declared[i].name, &|i, v| {
                declared[i].rule.check_value(v)
            });
        }
        self.input_polynomials.fields(f);
        f.reals("states", &mut self.values.states);
        for (value, declared) in self.values.outputs.iter_mut().zip(decl.outputs) {
            if declared.initial.is_exact() {
                f.computed_real(declared.name, value);
            }
        }
        // The runtime's solver parameters and what the integrator carries between steps.
        f.member(SOLVER.name, &mut self.solver.method, &Method::ALL);
        f.ruled_real(FIXED_STEP.name, &mut self.solver.fixed_step, &|v| {
            FIXED_STEP.rule.check_value(v)
        });
        self.integrator.fields(f);
    }

    /// The length of the payload, which depends only on the model (measured once, by
    /// [`Instance::new`]).
    pub(super) fn measure_fmu_state(&mut self) -> usize {
        let mut measure = Measure::default();
        self.fmu_state_fields(&mut measure);
        measure.0
    }

    /// Writes the instance's in-memory FMU state into `out`, its payload overwritten in
    /// place (a state of this model reused allocates nothing).
    pub fn save_fmu_state(&mut self, out: &mut InMemory) {
        out.standard = self.standard;
        out.interface = self.interface;
        let length = self.fmu_state_length;
        self.fmu_state_fields(&mut fmu_state::payload_writer(&mut out.payload, length));
    }

    /// An in-memory FMU state of this instance's standard and interface with `payload`, one
    /// that [`Instance::check_fmu_state`] found sound.
    pub fn fmu_state_of_payload(&self, payload: Vec<u8>) -> InMemory {
        InMemory {
            standard: self.standard,
            interface: self.interface,
            payload,
        }
    }

    /// The size of the serialized form of an in-memory FMU state.
    pub fn serialized_fmu_state_size(&self, payload: &[u8]) -> usize {
        fmu_state::serialized_size(self.guid, payload)
    }

    /// Writes the serialized form of an in-memory FMU state into `out` (at least
    /// [`Instance::serialized_fmu_state_size`] long).
    pub fn serialize_fmu_state(&self, payload: &[u8], out: &mut [u8]) {
        fmu_state::serialize_into(self.guid, payload, out);
    }

    /// The payload of serialized `bytes` when they are a sound FMU state of this model and
    /// interface (header, length, checksum, every value against its rule); changes nothing.
    pub fn check_fmu_state<'a>(&mut self, function: &str, bytes: &'a [u8]) -> FmiResult<&'a [u8]> {
        let refuse =
            |why: String| FmiError::error(format!("{function}: {why}; nothing was changed"));
        let payload =
            fmu_state::payload(bytes, self.guid, self.fmu_state_length).map_err(refuse)?;
        let mut check = Reader::checking(payload);
        self.fmu_state_fields(&mut check);
        check.finish().map_err(refuse)?;
        Ok(payload)
    }

    /// Restores an in-memory FMU state (saved by [`Instance::save_fmu_state`] of this model,
    /// or made of bytes [`Instance::check_fmu_state`] found sound): all of it or, when it
    /// belongs to another standard or interface, nothing. Its values obeyed their rules when
    /// they were saved, so the restore copies them without checking them again.
    pub fn restore_fmu_state(&mut self, function: &str, saved: &InMemory) -> FmiResult {
        let refuse =
            |why: String| FmiError::error(format!("{function}: {why}; nothing was changed"));
        if saved.standard != self.standard {
            return Err(refuse(format!(
                "FMUstate was saved by an {} instance; this one is {}'s",
                saved.standard.name(),
                self.standard.name()
            )));
        }
        if saved.interface != self.interface {
            return Err(refuse(format!(
                "it was saved with fmuType = {}; this instance has fmuType = {}",
                fmu_type(saved.interface),
                fmu_type(self.interface)
            )));
        }
        if saved.payload.len() != self.fmu_state_length {
            return Err(refuse(format!(
                "the payload has {} bytes; an FMU state of this model has {}",
                saved.payload.len(),
                self.fmu_state_length
            )));
        }
        self.fmu_state_fields(&mut OwnReader::new(&saved.payload));
        // The integrator continues from the point and the held step the state carries.
        self.computed = super::Computed::Stale;
        self.log_event(|| {
            format!(
                "FMU state restored: t = {}, state {}",
                self.time,
                self.standard.state_name(self.state)
            )
        });
        Ok(Status::Ok)
    }
}

fn fmu_type(interface: Interface) -> u32 {
    match interface {
        Interface::ModelExchange => FMI2_MODEL_EXCHANGE as u32,
        Interface::CoSimulation => FMI2_CO_SIMULATION as u32,
    }
}

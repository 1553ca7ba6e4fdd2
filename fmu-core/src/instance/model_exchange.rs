//! The Model Exchange functions of an instance: the host integrates, the FMU evaluates.
//! The models have no events (zero event indicators), so event mode is passed through once
//! after initialization and whenever a host enters it on its own.

use super::{FmiError, FmiResult, Instance};
use crate::c_types::{fmi2EventInfo, Status, FMI2_FALSE};
use crate::call_sequence::InstanceState;
use crate::model::{Model, Slices};

impl<M: Model> Instance<M> {
    /// `nx` of a state vector passed by the host must be the number of states.
    fn check_state_count(&self, function: &str, n: usize) -> FmiResult<()> {
        let nx = M::DECLARATION.states.len();
        if n == nx {
            return Ok(());
        }
        Err(FmiError::error(format!(
            "{function}: nx = {n}, but {} has {nx} continuous states",
            M::DECLARATION.name
        )))
    }

    pub fn enter_event_mode(&mut self) -> FmiResult {
        self.state = InstanceState::EventMode;
        Ok(Status::Ok)
    }

    /// Nothing is discrete: no iteration needed, no state changed, no time event ahead.
    pub fn new_discrete_states(&mut self, info: &mut fmi2EventInfo) -> FmiResult {
        *info = fmi2EventInfo {
            new_discrete_states_needed: FMI2_FALSE,
            terminate_simulation: FMI2_FALSE,
            nominals_of_continuous_states_changed: FMI2_FALSE,
            values_of_continuous_states_changed: FMI2_FALSE,
            next_event_time_defined: FMI2_FALSE,
            next_event_time: 0.0,
        };
        Ok(Status::Ok)
    }

    pub fn enter_continuous_time_mode(&mut self) -> FmiResult {
        self.state = InstanceState::ContinuousTimeMode;
        self.log_event(|| format!("continuous-time mode at t = {}", self.time));
        Ok(Status::Ok)
    }

    /// `(enterEventMode, terminateSimulation)`: neither, ever (no step events, no end
    /// condition of the model's own).
    pub fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        Ok((false, false))
    }

    pub fn set_time(&mut self, time: f64) -> FmiResult {
        if !time.is_finite() {
            return Err(FmiError::error(format!(
                "fmi2SetTime: time = {time} must be finite"
            )));
        }
        // The equations do not depend on time explicitly: the cache stays valid.
        self.time = time;
        Ok(Status::Ok)
    }

    /// Sets all states or none.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmiResult {
        const F: &str = "fmi2SetContinuousStates";
        self.check_state_count(F, x.len())?;
        let decl = &M::DECLARATION;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FmiError::error(format!(
                "{F}: x[{i}] ({}) = {} is refused: states must be finite",
                decl.states[i].name, x[i]
            )));
        }
        M::slice_check_states(x)
            .map_err(|rule| FmiError::error(format!("{F}: {rule}; nothing was set")))?;
        self.values.states.copy_from_slice(x);
        self.computed = super::Computed::Stale;
        self.integrator.restart();
        Ok(Status::Ok)
    }

    /// The state derivatives at the current time, states and inputs; `fmi2Discard` when
    /// they are not finite there (the host's integrator should try a shorter step).
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        const F: &str = "fmi2GetDerivatives";
        self.check_state_count(F, out.len())?;
        self.compute();
        out.copy_from_slice(&self.values.derivatives);
        match out.iter().position(|v| !v.is_finite()) {
            None => Ok(Status::Ok),
            Some(i) => Err(FmiError::discard(format!(
                "{F}: der({}) = {} is not finite at t = {}",
                M::DECLARATION.states[i].name,
                out[i],
                self.time
            ))),
        }
    }

    /// There are no event indicators: `ni` must be 0.
    pub fn get_event_indicators(&mut self, n: usize) -> FmiResult {
        if n == 0 {
            return Ok(Status::Ok);
        }
        Err(FmiError::error(format!(
            "fmi2GetEventIndicators: ni = {n}, but {} has no event indicators (numberOfEventIndicators=\"0\")",
            M::DECLARATION.name
        )))
    }

    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_state_count("fmi2GetContinuousStates", out.len())?;
        out.copy_from_slice(&self.values.states);
        Ok(Status::Ok)
    }

    /// The declared nominal values, as in the XML: the typical magnitudes of the states,
    /// which hosts use to scale their integrators' absolute tolerances.
    pub fn get_nominals_of_continuous_states(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_state_count("fmi2GetNominalsOfContinuousStates", out.len())?;
        for (o, s) in out.iter_mut().zip(M::DECLARATION.states) {
            *o = s.nominal;
        }
        Ok(Status::Ok)
    }
}

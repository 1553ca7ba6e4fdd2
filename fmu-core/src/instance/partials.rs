//! Derivatives an instance gives and takes besides its states': directional derivatives
//! (`fmi2GetDirectionalDerivative`, both interfaces), the input derivatives a Co-Simulation
//! host sets (`fmi2SetRealInputDerivatives`) and the output derivatives it gets
//! (`fmi2GetRealOutputDerivatives`). All are exact: dual numbers through the model's own
//! equations ([`crate::derivatives`]), no finite differences.

use super::{place_of, FmiError, FmiResult, Instance};
use crate::c_types::Status;
use crate::call_sequence::Standard;
use crate::declaration::Slot;
use crate::derivatives::{Duals, MAX_DERIVATIVE_ORDER};
use crate::model::Model;
use crate::variables::{Phase, Place, Role, Variable, INPUT, KNOWN, OUTPUT, UNKNOWN};

impl<M: Model> Instance<M> {
    /// The slot of `vr`, refused unless it has `role`; `argument` names the host's array.
    fn slot_in_role(
        &self,
        function: &str,
        argument: &str,
        vr: u32,
        role: &Role,
    ) -> FmiResult<Slot> {
        let variable = Variable::of(&M::DECLARATION, self.place(function, vr)?);
        match variable.slot() {
            Some(slot) if (role.accepts)(&variable, Phase::of(self.state)) => Ok(slot),
            // FMI 3.0's argument names differ, and an array's element is named as declared.
            _ if self.standard == Standard::Fmi3 => Err(FmiError::error(format!(
                "{function}: {} is not {}",
                self.label(vr),
                role.name
            ))),
            _ => Err(FmiError::error(format!(
                "{function}: {argument} {vr} ({}) is not {}",
                variable.name, role.name
            ))),
        }
    }

    /// The directional derivative of the unknowns (state derivatives, outputs, states) in
    /// the direction `seeds` of the knowns at the current point: states, inputs and
    /// parameters, or before initialization ends parameters, inputs and the exact states and
    /// outputs, through which the calculated states change. Every argument is checked before
    /// anything is computed.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seeds: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        const F: &str = "fmi2GetDirectionalDerivative";
        let decl = &M::DECLARATION;
        for (&vr, &seed) in knowns.iter().zip(seeds) {
            self.slot_in_role(F, "vKnown_ref", vr, &KNOWN)?;
            if !seed.is_finite() {
                return Err(FmiError::error(format!(
                    "{F}: dvKnown = {seed} for {} must be finite",
                    self.label(vr)
                )));
            }
        }
        for &vr in unknowns {
            self.slot_in_role(F, "vUnknown_ref", vr, &UNKNOWN)?;
        }
        let initializing = self.before_initialization_ends();
        let v = &self.values;
        let duals = self.duals.get_or_insert_with(|| Box::new(Duals::new(decl)));
        if initializing {
            duals.at_initialization(&v.parameters, &v.inputs, &v.states, &v.outputs);
        } else {
            duals.at(&v.parameters, &v.inputs, &v.states);
        }
        for (&vr, &seed) in knowns.iter().zip(seeds) {
            if let Some(Place::Model(slot)) = place_of::<M>(vr) {
                duals.seed(slot, seed);
            }
        }
        duals.evaluate::<M>();
        for (&vr, o) in unknowns.iter().zip(out.iter_mut()) {
            *o = match place_of::<M>(vr) {
                Some(Place::Model(slot)) => duals.tangent(slot),
                _ => f64::NAN,
            };
        }
        self.discard_non_finite(F, "the derivative of ", unknowns, out)
    }

    /// Sets derivatives of inputs, all or none; a step then extrapolates the inputs with them.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> FmiResult {
        const F: &str = "fmi2SetRealInputDerivatives";
        let decl = &M::DECLARATION;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let slot = self.slot_in_role(F, "value reference", vr, &INPUT)?;
            let order = derivative_order(F, order, vr)?;
            if !value.is_finite() {
                return Err(FmiError::error(format!(
                    "{F}: derivative of order {order} of {} = {value} must be finite",
                    decl.name_of(slot)
                )));
            }
        }
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            if let (Slot::Input(i), Ok(order)) = (self.slot(F, vr)?, derivative_order(F, order, vr))
            {
                if self.input_polynomials.set_derivative(order, i, value) == Some(true) {
                    // The right-hand side ahead changes: the integration starts afresh here.
                    self.integrator.restart();
                }
            }
        }
        Ok(Status::Ok)
    }

    /// The time derivatives of outputs (states exposed as outputs and calculated outputs) at
    /// the current communication point, along the solution with the current input
    /// derivatives. Every argument is checked before anything is computed.
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> FmiResult {
        const F: &str = "fmi2GetRealOutputDerivatives";
        for (&vr, &order) in vrs.iter().zip(orders) {
            self.slot_in_role(F, "value reference", vr, &OUTPUT)?;
            derivative_order(F, order, vr)?;
        }
        self.compute();
        let v = &self.values;
        let [first, second] = self.input_polynomials.derivatives();
        let duals = self
            .duals
            .get_or_insert_with(|| Box::new(Duals::new(&M::DECLARATION)));
        duals.time_derivatives::<M>(
            &v.parameters,
            &v.inputs,
            first,
            second,
            &v.states,
            &v.derivatives,
        );
        for ((&vr, &order), o) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            // Both checked above.
            let (Some(Place::Model(slot)), Ok(order)) =
                (place_of::<M>(vr), derivative_order(F, order, vr))
            else {
                *o = f64::NAN;
                continue;
            };
            *o = duals
                .time_derivative(slot, order, &v.derivatives)
                .unwrap_or(f64::NAN);
        }
        self.discard_non_finite(F, "a time derivative of ", vrs, out)
    }
}

/// A derivative order from a host: 1 to [`MAX_DERIVATIVE_ORDER`].
fn derivative_order(function: &str, order: i32, vr: u32) -> FmiResult<usize> {
    match usize::try_from(order) {
        Ok(k @ 1..=MAX_DERIVATIVE_ORDER) => Ok(k),
        _ => Err(FmiError::error(format!(
            "{function}: order {order} for value reference {vr} is not supported: orders 1 to \
             {MAX_DERIVATIVE_ORDER} are (maxOutputDerivativeOrder=\"{MAX_DERIVATIVE_ORDER}\")"
        ))),
    }
}

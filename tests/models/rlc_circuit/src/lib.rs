//! A test-only model in units beyond mechanics: a series RLC circuit driven by a source
//! voltage, whose resistor heats up. The units test (`tests/physics/test_electrical_units.py`)
//! packages it, reads its `<UnitDefinitions>` and checks the circuit against the closed form
//! of the series RLC step response. Never among the shipped FMUs.
//!
//! Kirchhoff's voltage law around the loop, with the capacitor voltage `v_c` and the loop
//! current `i` as states:
//!
//!   C v_c' = i,    L i' = v_source - R i - v_c,
//!
//! and the resistor's temperature from its heat balance, heat capacity `c_th`, conductance
//! `g_th` to the ambient:
//!
//!   c_th T' = R i^2 - g_th (T - T_ambient).

use fmu_core::units::*;
use fmu_core::{
    Differentiable, Documentation, Experiment, Initial, Model, ModelDeclaration, Output, Real,
    Rule, Scalar, State,
};

pub struct RlcCircuit;

#[rustfmt::skip]
pub const DECLARATION: ModelDeclaration = ModelDeclaration {
    name: "RlcCircuit",
    description: "Test-only: a series RLC circuit whose resistor heats up",
    parameters: &[
        Real::new("R", 0, OHM, 10.0, Rule::Positive, "Resistance"),
        Real::new("L", 1, HENRY, 0.1, Rule::Positive, "Inductance"),
        Real::new("C", 2, FARAD, 1e-4, Rule::Positive, "Capacitance"),
        Real::new("c_th", 3, JOULE_PER_KELVIN, 0.01, Rule::Positive, "Heat capacity of the resistor"),
        Real::new("g_th", 4, WATT_PER_KELVIN, 0.005, Rule::Positive, "Thermal conductance from the resistor to the ambient"),
        Real::new("T_ambient", 5, KELVIN, 293.15, Rule::Positive, "Ambient temperature"),
    ],
    inputs: &[Real::new("v_source", 10, VOLT, 12.0, Rule::Finite, "Source voltage")],
    states: &[
        State::new("v_c", 20, 30, VOLT, VOLT_PER_SECOND, Initial::Exact(0.0), "Capacitor voltage"),
        State::new("i", 21, 31, AMPERE, AMPERE_PER_SECOND, Initial::Exact(0.0), "Loop current"),
        State {
            nominal: 300.0,
            ..State::new("T", 22, 32, KELVIN, KELVIN_PER_SECOND, Initial::Exact(293.15), "Resistor temperature")
        },
    ],
    outputs: &[
        Output::calculated("power", 40, WATT, "Power the resistor dissipates, R i^2"),
        Output::calculated("stored_energy", 41, JOULE, "Energy in the capacitor and the inductor, C v_c^2 / 2 + L i^2 / 2"),
        Output::calculated("charge", 42, COULOMB, "Charge on the capacitor, C v_c"),
    ],
    default_experiment: Experiment {
        start_time: 0.0,
        stop_time: 0.2,
        step_size: 1e-3,
        tolerance: 1e-8,
    },
    documentation: Documentation {
        summary: "Test-only: a series RLC circuit driven by v_source, whose resistor heats up.",
        equations:
            "C v_c' = i\nL i' = v_source - R i - v_c\nc_th T' = R i^2 - g_th (T - T_ambient)",
        parameter_source: "none: a test fixture (underdamped: R = 10 Ohm < 2 sqrt(L / C) = 63 Ohm)",
    },
};

impl Model for RlcCircuit {
    const DECLARATION: ModelDeclaration = DECLARATION;

    fn derivatives<T: Differentiable>(p: &[T], u: &[T], x: &[T], dx: &mut [T]) {
        let [resistance, inductance, capacitance, heat_capacity, conductance, ambient] =
            fmu_core::unpack(p);
        let [v_source] = fmu_core::unpack(u);
        let [v_c, i, temperature] = fmu_core::unpack(x);
        dx[0] = i / capacitance;
        dx[1] = (v_source - resistance * i - v_c) / inductance;
        dx[2] = (resistance * i * i - conductance * (temperature - ambient)) / heat_capacity;
    }

    fn outputs<T: Scalar>(p: &[T], _u: &[T], x: &[T], y: &mut [T]) {
        let [resistance, inductance, capacitance, _, _, _] = fmu_core::unpack(p);
        let [v_c, i, _temperature] = fmu_core::unpack(x);
        let half = T::constant(0.5);
        y[0] = resistance * i * i;
        y[1] = half * capacitance * v_c * v_c + half * inductance * i * i;
        y[2] = capacitance * v_c;
    }
}

fmu_core::export_fmi2!(RlcCircuit);
fmu_core::export_fmi3!(RlcCircuit);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declaration_is_consistent() {
        DECLARATION.check().unwrap();
    }
}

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
    Differentiable, Documentation, Experiment, Model, Output, Real, Rule, Scalar, State,
};

pub struct RlcCircuit;

fmu_core::declare_model! {
    RlcCircuit {
        description: "Test-only: a series RLC circuit whose resistor heats up",
        parameters: {
            R: Real::new(OHM, 10.0, Rule::Positive, "Resistance"),
            L: Real::new(HENRY, 0.1, Rule::Positive, "Inductance"),
            C: Real::new(FARAD, 1e-4, Rule::Positive, "Capacitance"),
            c_th: Real::new(JOULE_PER_KELVIN, 0.01, Rule::Positive, "Heat capacity of the resistor"),
            g_th: Real::new(WATT_PER_KELVIN, 0.005, Rule::Positive, "Thermal conductance from the resistor to the ambient"),
            T_ambient: Real::new(KELVIN, 293.15, Rule::Positive, "Ambient temperature"),
        },
        inputs @ 10: {
            v_source: Real::new(VOLT, 12.0, Rule::Finite, "Source voltage"),
        },
        // The derivatives' units follow: V/s, A/s, K/s.
        states @ 20, derivatives @ +10: {
            v_c: State::exact(VOLT, 0.0, "Capacitor voltage"),
            i: State::exact(AMPERE, 0.0, "Loop current"),
            T: State::exact(KELVIN, 293.15, "Resistor temperature").with_nominal(300.0),
        },
        outputs @ 40: {
            power: Output::calculated(WATT, "Power the resistor dissipates, R i^2"),
            stored_energy: Output::calculated(JOULE, "Energy in the capacitor and the inductor, C v_c^2 / 2 + L i^2 / 2"),
            charge: Output::calculated(COULOMB, "Charge on the capacitor, C v_c"),
        },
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
    }
}

impl Model for RlcCircuit {
    fn derivatives<T: Differentiable>(
        p: &Parameters<T>,
        u: &Inputs<T>,
        x: &States<T>,
        dx: &mut States<T>,
    ) {
        let Parameters {
            R: resistance,
            L: inductance,
            C: capacitance,
            c_th,
            g_th,
            T_ambient: ambient,
        } = *p;
        let States { v_c, i, T: temperature } = *x;
        dx.v_c = i / capacitance;
        dx.i = (u.v_source - resistance * i - v_c) / inductance;
        dx.T = (resistance * i * i - g_th * (temperature - ambient)) / c_th;
    }

    fn outputs<T: Scalar>(p: &Parameters<T>, _u: &Inputs<T>, x: &States<T>, y: &mut Outputs<T>) {
        let Parameters { R: resistance, L: inductance, C: capacitance, .. } = *p;
        let States { v_c, i, .. } = *x;
        let half = T::constant(0.5);
        y.power = resistance * i * i;
        y.stored_energy = half * capacitance * v_c * v_c + half * inductance * i * i;
        y.charge = capacitance * v_c;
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

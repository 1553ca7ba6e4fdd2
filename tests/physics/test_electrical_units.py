"""Units beyond mechanics, through the test-only FMU RlcCircuit (tests/models/rlc_circuit):
its <UnitDefinitions> carry the SI exponents of V, A, Ohm, F, H, C, W, J, K, J/K and W/K
(checked here against their definitions, not against the crate), Kelvin's display unit degC
with its offset, fmpy validates it, and the circuit follows the closed form of the series RLC
step response.

The reference: with e = v_c - V, Kirchhoff's voltage law C v_c' = i, L i' = V - R i - v_c is
e'' + 2 a e' + w0^2 e = 0 with a = R / (2 L), w0^2 = 1 / (L C); from rest (e(0) = -V, e'(0) = 0)
and underdamped (a < w0), with wd = sqrt(w0^2 - a^2):
    e(t) = exp(-a t) e(0) (cos wd t + a / wd sin wd t),
    i(t) = C e'(t) = -C exp(-a t) w0^2 e(0) / wd sin wd t.
The resistor temperature c_th T' = R i^2 - g_th (T - T_ambient) is integrated by scipy with
that closed-form current.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from packaged import locate_test_fmu

MODEL = "RlcCircuit"

# Exponents of the SI base units, from each unit's definition (BIPM, SI Brochure table 4).
SI_EXPONENTS = {
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},  # W / A
    "A": {"A": 1},
    "A/s": {"A": 1, "s": -1},
    "V/s": {"kg": 1, "m": 2, "s": -4, "A": -1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2},  # V / A
    "F": {"kg": -1, "m": -2, "s": 4, "A": 2},  # C / V
    "H": {"kg": 1, "m": 2, "s": -2, "A": -2},  # Wb / A = V s / A
    "C": {"s": 1, "A": 1},
    "W": {"kg": 1, "m": 2, "s": -3},
    "J": {"kg": 1, "m": 2, "s": -2},
    "K": {"K": 1},
    "K/s": {"K": 1, "s": -1},
    "J/K": {"kg": 1, "m": 2, "s": -2, "K": -1},
    "W/K": {"kg": 1, "m": 2, "s": -3, "K": -1},
    "s": {"s": 1},  # the runtime's fixed_step
}


def _units() -> dict[str, ET.Element]:
    with zipfile.ZipFile(locate_test_fmu(MODEL)) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    return {unit.get("name"): unit for unit in root.iter("Unit")}


def test_electrical_and_thermal_units_have_their_si_exponents():
    units = _units()
    assert set(units) == set(SI_EXPONENTS), sorted(units)
    for name, expected in SI_EXPONENTS.items():
        base = units[name].find("BaseUnit")
        exponents = {k: int(v) for k, v in base.attrib.items() if k not in ("factor", "offset")}
        assert exponents == expected, name
        assert "factor" not in base.attrib and "offset" not in base.attrib, name


def test_kelvin_is_displayed_in_degrees_celsius():
    display = _units()["K"].find("DisplayUnit")
    assert display.get("name") == "degC"
    # DisplayUnit_value = factor * Unit_value + offset: 293.15 K is 20 degC.
    assert float(display.get("factor", "1")) * 293.15 + float(display.get("offset")) == 20.0
    temperature = next(v for v in read_model_description(str(locate_test_fmu(MODEL))).modelVariables if v.name == "T")
    assert (temperature.unit, temperature.displayUnit) == ("K", "degC")


def test_the_circuit_fmu_validates_in_fmpy():
    assert validate_fmu(str(locate_test_fmu(MODEL))) == []


def test_the_circuit_follows_the_closed_form_step_response():
    R, L, C, c_th, g_th, T_ambient, V = 10.0, 0.1, 1e-4, 0.01, 0.005, 293.15, 12.0
    result = simulate_fmu(
        str(locate_test_fmu(MODEL)),
        stop_time=0.2,
        output_interval=1e-3,
        output=["v_c", "i", "T", "power", "charge"],
    )
    t = result["time"]
    a, w0 = R / (2 * L), 1 / math.sqrt(L * C)
    assert a < w0, "the reference is the underdamped solution"
    wd = math.sqrt(w0**2 - a**2)
    e0 = -V
    v_c = V + np.exp(-a * t) * e0 * (np.cos(wd * t) + a / wd * np.sin(wd * t))
    current = -C * np.exp(-a * t) * w0**2 * e0 / wd * np.sin(wd * t)
    assert np.abs(result["v_c"] - v_c).max() <= 1e-6 * V
    assert np.abs(result["i"] - current).max() <= 1e-6 * np.abs(current).max()
    assert np.abs(result["power"] - R * current**2).max() <= 1e-5 * (R * current**2).max()
    assert np.abs(result["charge"] - C * v_c).max() <= 1e-6 * C * V

    def heat(time, temperature):
        i = -C * math.exp(-a * time) * w0**2 * e0 / wd * math.sin(wd * time)
        return [(R * i * i - g_th * (temperature[0] - T_ambient)) / c_th]

    reference = solve_ivp(heat, (0.0, 0.2), [T_ambient], t_eval=t, method="DOP853", rtol=1e-12, atol=1e-12, max_step=1e-4)
    assert np.abs(result["T"] - reference.y[0]).max() <= 1e-6
    # The resistor warms by about the energy the source delivered past what the capacitor holds.
    assert result["T"][-1] > T_ambient + 0.5

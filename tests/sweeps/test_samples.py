"""Sample generation, metrics and the CLI's `sample` command: no runs, no cluster."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import fmu_sweep
from fmu_sweep import parse_metric, parse_vary
from fmu_sweep.samples import generate, read_csv, write_csv

from conftest import locate_fmu


@pytest.fixture(scope="module")
def quadrotor():
    return fmu_sweep.load(fmu=locate_fmu("Quadrotor"))


def test_relative_and_absolute_ranges_are_around_the_declared_start_values(quadrotor):
    mass = parse_vary(quadrotor, "m=+-20%")
    assert (mass.low, mass.centre, mass.high) == pytest.approx((0.4, 0.5, 0.6), abs=1e-15)
    beta = parse_vary(quadrotor, "beta=±0.1")
    assert (beta.low, beta.high, beta.spread) == pytest.approx((-0.1, 0.1, 0.1))
    assert parse_vary(quadrotor, "L=0.1:0.2").centre == pytest.approx(0.15)
    with pytest.raises(ValueError, match="starts at 0"):
        parse_vary(quadrotor, "beta=+-10%")
    with pytest.raises(ValueError, match="NAME=LOW:HIGH"):
        parse_vary(quadrotor, "mass=+-10%")


def test_a_latin_hypercube_has_one_point_in_each_stratum_of_each_variable(quadrotor):
    ranges = [parse_vary(quadrotor, v) for v in ("m=+-20%", "L=0.1:0.2")]
    samples = generate(quadrotor, "lhs", ranges, 50, seed=3)
    for k, r in enumerate(ranges):
        strata = np.floor((samples.values[:, k] - r.low) / (r.high - r.low) * 50).astype(int)
        assert sorted(strata) == list(range(50))


def test_grid_sobol_uniform_and_normal_samples(quadrotor):
    ranges = [parse_vary(quadrotor, v) for v in ("m=+-20%", "L=0.1:0.2", "g=9:10")]
    grid = generate(quadrotor, "grid", ranges, levels=4)
    assert grid.values.shape == (64, 3) and len({tuple(row) for row in grid.values}) == 64
    assert set(grid.values[:, 1]) == set(np.linspace(0.1, 0.2, 4))
    sobol = generate(quadrotor, "sobol", ranges, 64, seed=1)
    # A scrambled Sobol' sequence of 2^6 points puts 2^5 in each half of every axis.
    assert all(np.sum(sobol.values[:, k] < (r.low + r.high) / 2) == 32 for k, r in enumerate(ranges))
    uniform = generate(quadrotor, "uniform", ranges, 1000, seed=1)
    assert all(r.low <= x <= r.high for k, r in enumerate(ranges) for x in uniform.values[:, k])
    normal = generate(quadrotor, "normal", [parse_vary(quadrotor, "m=+-10%")], 4000, seed=1)
    assert normal.values[:, 0].mean() == pytest.approx(0.5, abs=3 * 0.05 / math.sqrt(4000))
    assert normal.values[:, 0].std() == pytest.approx(0.05, rel=0.05)
    fixed = generate(quadrotor, "uniform", ranges[:1], 3, fixed={"solver": 3})
    assert fixed.columns == ["m", "solver"] and list(fixed.values[:, 1]) == [3, 3, 3]


def test_a_samples_file_reads_back_bitwise(quadrotor, tmp_path):
    samples = generate(quadrotor, "lhs", [parse_vary(quadrotor, "m=+-20%")], 20, seed=5)
    write_csv(samples, tmp_path / "s.csv")
    again = read_csv(tmp_path / "s.csv")
    assert again.columns == samples.columns and again.values.tobytes() == samples.values.tobytes()


def test_the_sample_command_writes_a_csv_the_run_command_reads(tmp_path):
    out = tmp_path / "s.csv"
    done = subprocess.run([sys.executable, "-m", "fmu_sweep", "sample", "--fmu", str(locate_fmu("Quadrotor")),
                           "--method", "grid", "--levels", "3", "--vary", "m=+-20%", "--vary", "beta=-0.5:0.5",
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    samples = read_csv(out)
    assert samples.columns == ["m", "beta"] and len(samples) == 9


def test_metrics():
    t = np.arange(6) * 0.5
    v = np.array([0.0, 2.0, -3.0, 1.04, 0.98, 1.0])
    assert parse_metric("max_abs(x)").evaluate(t, v) == 3.0
    assert parse_metric("final(x)").evaluate(t, v) == 1.0
    assert parse_metric("min(x)").evaluate(t, v) == -3.0
    assert parse_metric("rms(x)").evaluate(t, v) == pytest.approx(math.sqrt(np.mean(v * v)))
    # From t = 1.5 on, |v - 1| <= 0.05 holds to the end.
    assert parse_metric("settling_time(x, 1, 0.05)").evaluate(t, v) == 1.5
    assert parse_metric("settling_time(x, 0.05)").evaluate(t, v) == 1.5
    assert parse_metric("settling_time(x, 1, 0.01)").evaluate(t, v) == 2.5
    assert math.isnan(parse_metric("settling_time(x, 2, 0.01)").evaluate(t, v))
    assert parse_metric("settling_time(x, 0, 10)").evaluate(t, v) == 0.0
    for bad in ("max_abs(x, 1)", "settling_time(x)", "peak(x)", "max_abs(x); import os", "final(x"):
        with pytest.raises(ValueError):
            parse_metric(bad)


def test_bounds_and_types_the_xml_declares_are_rules_of_a_sample():
    from fmu_sweep.description import Variable

    bounded = Variable("k", 0, "Real", "parameter", "fixed", "exact", 1.0, minimum=0.0, maximum=10.0)
    assert bounded.value_rule(5.0) is None
    assert bounded.value_rule(-1.0) == "below min=0.0 in modelDescription.xml"
    assert bounded.value_rule(11.0) == "above max=10.0 in modelDescription.xml"
    count = Variable("n", 1, "Integer", "parameter", "fixed", "exact", 1.0)
    assert count.value_rule(2.5) == "Integer takes whole numbers"
    flag = Variable("b", 2, "Boolean", "parameter", "fixed", "exact", 0.0)
    assert flag.value_rule(2.0) == "Boolean takes 0 or 1"
    output = Variable("y", 3, "Real", "output", "continuous", "calculated", None)
    assert "section 2.2.7" in output.settable_rule()

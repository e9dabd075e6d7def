"""Stability verdicts that cannot be wrong, and no NaN printed as a result (follow-up of issue 13).

The test pipe is examples/straight_pipe.yaml: steel, clamped-clamped, L = 1 m, D = 10 mm, t = 1 mm,
water. Its divergence flow is the clamped-clamped column's buckling load m_f U^2 = 4 pi^2 EI / L^2
(Paidoussis vol. 1, section 3.4), Phi_c = m_f U_c = 2 pi sqrt(m_f EI) / L = 10.72 kg/s (computed
below). Far beyond it (1e4, 1e10 kg/s) the shift-invert basis holds only the stable modes, so the
verdict must come from the full stiffness test.
Run: python -m pytest -q tests/test_hardening_verdicts.py --cmfm build/apps/cmfm
"""
import json
import math
import pathlib

import pytest

from cli_support import run

HERE = pathlib.Path(__file__).resolve().parent
EXAMPLES = HERE.parent / "examples"
PIPE = EXAMPLES / "straight_pipe.yaml"
WINDOW = EXAMPLES / "window_cmfm.yaml"

OUTER, INNER, YOUNG, WATER = 10e-3, 8e-3, 200e9, 1000.0
INERTIA = math.pi / 64 * (OUTER**4 - INNER**4)
FLUID_MASS = WATER * math.pi / 4 * INNER**2
DIVERGENCE_FLOW = 2 * math.pi * math.sqrt(FLUID_MASS * YOUNG * INERTIA) / 1.0


def test_the_tester_flows_are_beyond_divergence():
    # The flows below are chosen beyond the closed-form divergence flow (10.72 kg/s), 12 just so.
    assert 10.5 < DIVERGENCE_FLOW < 11.0


def pipe_with_sensors(tmp_path, second_direction="[0, 1, 0]"):
    """The straight pipe with sensors s1 (y, at L/4) and s2 (at 3L/4, along second_direction) and
    s3z (z, at 3L/4)."""
    text = PIPE.read_text()
    text = text.replace(
        "      middle: {arc_length: L/2}",
        "      middle: {arc_length: L/2}\n      quarter: {arc_length: L/4}\n      three_quarter: {arc_length: 3*L/4}")
    text += ("  s1: {relative: [pipe.quarter, casing], direction: [0, 1, 0]}\n"
             f"  s2: {{relative: [pipe.three_quarter, casing], direction: {second_direction}}}\n"
             "  s3z: {relative: [pipe.three_quarter, casing], direction: [0, 0, 1]}\n")
    path = tmp_path / "pipe_sensors.yaml"
    path.write_text(text)
    return path


# F1: far beyond divergence the basis misses the diverged modes; the full stiffness decides.
@pytest.mark.parametrize("flow", ["1e4", "1e10"])
def test_modes_far_beyond_divergence_is_unstable(cmfm, flow):
    status, out, err = run(cmfm, "modes", PIPE, "--flow", flow, "--json")
    assert status == 0, err
    stability = json.loads(out)["stability"]
    assert stability["stable"] is False
    assert stability["stiffness_positive_definite"] is False
    assert stability["divergence_outside_basis"] is True
    status, out, err = run(cmfm, "modes", PIPE, "--flow", flow)
    assert status == 0, err
    assert "stability: UNSTABLE, beyond divergence" in out and "missed the diverged modes" in out
    assert "stability: stable" not in out
    status, out, err = run(cmfm, "modes", PIPE, "--flow", flow, "--strict")
    assert status == 1 and "is unstable (--strict): divergence" in err, err


def test_window_far_beyond_divergence_is_refused_under_strict(cmfm):
    status, out, err = run(cmfm, "modes", WINDOW, "--flow", "100", "--strict")
    assert status == 1 and "unstable" in err, (out, err)


def test_below_divergence_is_stable_with_a_positive_definite_stiffness(cmfm):
    # The other side of F1's rule: 10 kg/s < Phi_c stays stable (the rule must not fire there).
    status, out, err = run(cmfm, "modes", PIPE, "--flow", "10", "--json", "--strict")
    assert status == 0, err
    stability = json.loads(out)["stability"]
    assert stability["stable"] is True and stability["stiffness_positive_definite"] is True
    assert stability["divergence_outside_basis"] is False


# F2: coriolis beyond divergence, on a mode that has lost its frequency.
def test_coriolis_beyond_divergence_says_unstable(cmfm, tmp_path):
    model = pipe_with_sensors(tmp_path)
    status, out, err = run(cmfm, "coriolis", model, "--mode", "3", "--sensors", "s1,s2", "--flow", "12")
    assert status == 1, (out, err)
    assert "beyond divergence or flutter" in err and "mode 3 has no frequency" in err, err
    assert "divergence, s = " in err or "missed the diverged modes" in err, err
    assert ":1:1:" not in err
    # The sparse solve picks the oscillating mode nearest the target: a result, marked unstable.
    status, out, err = run(cmfm, "coriolis", model, "--mode", "3", "--sensors", "s1,s2", "--flow", "12",
                           "--method", "sparse", "--json")
    assert status == 0, err
    assert json.loads(out)["stable"] is False


# F3: a degenerate pair seen by a y and a z sensor has no phase of its own.
def test_sweep_warns_once_about_a_degenerate_mode_and_refuses_under_strict(cmfm, tmp_path):
    model = pipe_with_sensors(tmp_path)
    status, out, err = run(cmfm, "sweep", model, "--flow", "0:1:3", "--mode", "1", "--sensors", "s1,s3z",
                           "--json")
    assert status == 0, err
    assert err.count("warning:") == 1 and "is degenerate" in err, err
    warnings = json.loads(out)["warnings"]
    assert len(warnings) == 1 and "is degenerate" in warnings[0]
    status, out, err = run(cmfm, "sweep", model, "--flow", "0:1:3", "--mode", "1", "--sensors", "s1,s3z",
                           "--strict")
    assert status == 2 and "error:" in err and "--sensors s1,s3z" in err and "is degenerate" in err, err
    # Sensors in the same direction see one combination: no warning (the test can fail both ways).
    status, out, err = run(cmfm, "sweep", model, "--flow", "0:1:3", "--mode", "1", "--sensors", "s1,s2",
                           "--json", "--strict")
    assert status == 0 and "warning" not in err and "warnings" not in json.loads(out), err


# F7: huge finite inputs overflow; never a NaN as a result, never an internal error.
def assert_numerical_failure(status, out, err):
    assert status == 1, (status, out, err)
    assert "nan" not in (out + err).lower() and "internal error" not in err
    assert "not finite" in err or "overflow" in err, err


@pytest.mark.parametrize("method", ["projection", "sparse"])
def test_coriolis_at_an_absurd_flow_fails_without_nan(cmfm, tmp_path, method):
    # 1e150 kg/s is 1e149 times the divergence flow: the answer is the instability (exit 1), and
    # whatever the solver's products do there, no NaN reaches the output.
    model = pipe_with_sensors(tmp_path)
    status, out, err = run(cmfm, "coriolis", model, "--mode", "1", "--sensors", "s1,s2", "--flow", "1e150",
                           "--method", method)
    assert status == 1 and "nan" not in (out + err).lower(), (status, out, err)
    assert "unstable" in err or "not finite" in err, err


def test_modes_at_a_flow_whose_square_overflows_is_a_numerical_failure(cmfm):
    assert_numerical_failure(*run(cmfm, "modes", PIPE, "--flow", "1e308"))


def test_frf_at_absurd_frequencies_is_a_numerical_failure(cmfm):
    assert_numerical_failure(*run(cmfm, "frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "1e299:1e300:3",
                                  "--method", "full"))


def test_reduced_frf_at_absurd_frequencies_prints_no_nan(cmfm):
    # The reduced response C (s I - A)^-1 B tends to 0 as |s| grows (D = 0 here): a finite result.
    status, out, err = run(cmfm, "frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "1e299:1e300:3",
                           "--method", "reduced")
    assert status == 0 and "nan" not in out.lower(), (out, err)

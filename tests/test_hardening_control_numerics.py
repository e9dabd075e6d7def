"""cmfm-control's numbers and messages at the edges (issue 13, sections 4 and 5, control side):
extreme mass ratios against an exact rational closed form, the ideal feed-forward's cancelled double
pole at 0 (marginal, not unstable), signed margins at every crossover against python-control,
strategy names that would share a CSV file, library errors at their place in the file, and --set
with the file's expression parser.
"""
import functools
import json
import math
import subprocess
from fractions import Fraction
from pathlib import Path

import control
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "control"
TWO_PI = 2 * math.pi


def run(cmfm_control, path, *extra, expect=0):
    result = subprocess.run([cmfm_control, str(path), *extra], capture_output=True, text=True, timeout=600)
    assert result.returncode == expect, result.stderr + result.stdout
    return result


def strategies_of(result):
    return {s["name"]: s for s in json.loads(result.stdout)["strategies"]}


@functools.lru_cache(maxsize=None)
def ch4_report(cmfm_control):
    """The JSON report of examples/control/ch4_stage.yaml, run once (its FxLMS simulation is the
    slow part under the sanitizers); the tests only read it."""
    return strategies_of(run(cmfm_control, EXAMPLES / "ch4_stage.yaml", "--json"))


def line_of(text, needle):
    """The 1-based line of the first line of `text` that contains `needle`."""
    return next(k for k, line in enumerate(text.splitlines(), 1) if needle in line)


# ---- extreme mass ratios (Ch. 3, Table 3.1 with another casing mass m1) ------------------------
M2, K1, D1, K2, D2 = 5.2e-5, 1.25e5, 20.0, 3.6, 9e-6


def exact_passive_attenuation_db(m1, f_hz):
    """|T_passive / T_reference| of ycor per a0 in exact rational arithmetic on the float inputs.
    The equations of motion solved by hand: with z_i = k_i + d_i s, P1 = m1 s^2 + z1 + z2,
    P2 = m2 s^2 + z2, ycor / a0 = -m2 z1 / (P1 P2 - z2^2) and, the tube on the floor,
    ycor / a0 = -m2 / P2; the ratio is z1 P2 / (P1 P2 - z2^2)."""
    m1, m2, k1, d1, k2, d2, w = map(Fraction, (m1, M2, K1, D1, K2, D2, TWO_PI * f_hz))

    def mul(a, b):
        return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])

    def add(a, b):
        return (a[0] + b[0], a[1] + b[1])

    s2 = (-w * w, Fraction(0))
    z1, z2 = (k1, w * d1), (k2, w * d2)
    p1 = add(add((m1 * s2[0], Fraction(0)), z1), z2)
    p2 = add((m2 * s2[0], Fraction(0)), z2)
    z2z2 = mul(z2, z2)
    determinant = add(mul(p1, p2), (-z2z2[0], -z2z2[1]))
    numerator = mul(z1, p2)
    ratio_squared = (numerator[0] ** 2 + numerator[1] ** 2) / (determinant[0] ** 2 + determinant[1] ** 2)
    return 10 * math.log10(ratio_squared)


@pytest.mark.parametrize("m1", ["6.5", "1e6", "1e9", "1e12"])
def test_passive_attenuation_keeps_its_precision_for_extreme_mass_ratios(cmfm_control, m1):
    # Before the fix m1 = 1e9 gave -136.5 dB against the exact -187.54 dB. 1e-4 dB: the value at
    # 87 Hz is interpolated in dB between grid points 0.05 Hz apart (ROI refinement), an error of
    # about (0.05 / 87)^2 * 40 / ln 10 = 6e-6 dB on this smooth -40 dB/decade curve; the solve
    # itself is exact to ~1e-12 dB (tests/control/test_numerics.cpp).
    result = run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", "--json", "--set", f"m1={m1}")
    computed = strategies_of(result)["passive"]["values"]["attenuation_at_actuation_db"]
    assert computed == pytest.approx(exact_passive_attenuation_db(float(m1), 87.0), abs=1e-4)


def test_the_issues_exact_value_at_m1_1e9():
    assert exact_passive_attenuation_db(1e9, 87.0) == pytest.approx(-187.5, abs=0.05)


# ---- the ideal feed-forward of Eq. 4.9 (Ch. 4 stage) ------------------------------------------
def ch4_with(tmp_path, *strategies):
    """examples/control/ch4_stage.yaml with only the passive strategy and these (FxLMS is slow)."""
    # BaseLoader: every scalar a string (YAML 1.1 would read the key 'on' as true); cmfm reads them.
    document = yaml.load((EXAMPLES / "ch4_stage.yaml").read_text(), Loader=yaml.BaseLoader)
    document["strategies"] = [document["strategies"][0], *strategies]
    document.pop("noise", None)
    document.pop("thesis", None)
    path = tmp_path / "ch4.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


IDEAL = {"label": "CFF", "reference": "a0", "actuate": "U",
         "ideal": {"stiffness": "k1", "damping": "d1", "actuator_pole_hz": "w_ind_hz"}}
C2 = {"label": "C2", "measure": "a1", "actuate": "U",
      "controller": [{"skyhook": {"damping": 30.8, "high_pass_hz": 1, "high_pass_damping_ratio": 0.7}}]}


def test_ideal_feedforward_is_marginal_with_a_vanishing_transmissibility(cmfm_control, tmp_path):
    path = ch4_with(tmp_path,
                    {"name": "ideal", "plant": "stage", "reference": "unity", "feedforward": [IDEAL]},
                    {"name": "ideal + C2", "plant": "stage", "reference": "unity", "feedback": [C2],
                     "feedforward": [IDEAL]})
    strategies = strategies_of(run(cmfm_control, path, "--json"))
    for name in ("ideal", "ideal + C2"):
        strategy = strategies[name]
        # C_FF's double pole at 0 is cancelled by the s^2 of U -> a1 (Eq. 4.6): on the axis, split
        # by round-off. T = G_a0 + G_U C_FF = 0 exactly (Eq. 4.9), so what is left is round-off:
        # |T| < 1e-9 (-180 dB) everywhere, against |T| ~ 1e-1 of the passive stage at 175 Hz.
        assert strategy["stability"] == "marginal", strategy
        assert strategy["values"]["peak_db"] < -180, strategy["values"]
        assert strategy["values"]["attenuation_at_actuation_db"] < -180
        poles = [complex(p["re"], p["im"]) for p in strategy["critical_poles_rad_s"]]
        assert poles and all(abs(p) < 1e-3 for p in poles), poles


def test_a_really_unstable_loop_is_still_unstable(cmfm_control):
    # C1 with the coil's own pole (Sec. 4.3) has closed-loop poles far right of the axis
    # (python-control agrees in tests/test_control_cli.py); no round-off cluster makes it marginal.
    strategies = ch4_report(cmfm_control)
    unstable = strategies["C1, w_ind = R/L"]
    assert unstable["stability"] == "UNSTABLE"
    assert max(p["re"] for p in unstable["critical_poles_rad_s"]) > 1.0


# ---- signed margins at every crossover, against python-control --------------------------------
SM1, SD1, SK1 = 0.2, 0.75, 7100.0
TM2, TD2, TK2 = 2.45e-5, 1.6e-5, 10.4


def ch4_c1_loop(w_ind_hz):
    """L = -C1 G_{a1,U} of Ch. 4 (Eq. 4.6-4.8) with the tube on the stage, as a python-control
    transfer function built from the equations of motion, independently of cmfm."""
    s = control.tf("s")
    ka, kv = SM1 * (30**2 / 22**2 - 1), 2 * 0.3 * SM1 * (TWO_PI * 30) ** 2 / (TWO_PI * 22)
    wf, wr, wz = TWO_PI, TWO_PI * 175, TWO_PI * 200
    c1 = -(ka * s + kv) * s / (s**2 + 1.4 * wf * s + wf**2) * wr**2 / (s**2 + 0.14 * wr * s + wr**2) * (s + wz) / wz
    z1, z2 = SK1 + SD1 * s, TK2 + TD2 * s
    p2 = TM2 * s**2 + z2
    w_ind = TWO_PI * w_ind_hz
    # a1 per force on the stage: s^2 P2 / ((m1 s^2 + z1 + z2) P2 - z2^2); the coil w / (s + w).
    plant = s**2 * p2 / ((SM1 * s**2 + z1 + z2) * p2 - z2 * z2) * w_ind / (s + w_ind)
    return control.minreal(-c1 * plant, verbose=False)


@pytest.mark.parametrize("name, w_ind_hz", [("C1, w_ind = R/L", 148.5), ("C1, w_ind = 300 Hz", 300.0),
                                            ("C1, w_ind = 1 kHz", 1000.0)])
def test_every_crossover_matches_python_control(cmfm_control, name, w_ind_hz):
    strategies = ch4_report(cmfm_control)
    loop = strategies[name]["loops"][0]
    gm, pm, _, w_180, w_c, _ = control.stability_margins(ch4_c1_loop(w_ind_hz), returnall=True)
    # python-control lists only phase crossovers with L < 0 on the real axis (as cmfm) and its
    # phase margins are (angle L mod 360) - 180 (as cmfm). Tolerances: 1e-9 relative in frequency
    # and 1e-8 dB / deg: cmfm bisects to 1e-12 in f, python-control solves for the polynomial roots
    # of L(iw); measured agreement 3e-13 in f and 7e-12 dB / deg, the margin left for other
    # platforms' round-off.
    expected_phase = sorted((w / TWO_PI, 20 * math.log10(g)) for w, g in zip(w_180, gm) if w > 0)
    expected_gain = sorted((w / TWO_PI, p) for w, p in zip(w_c, pm) if w > 0)
    computed_phase = [(c["frequency_hz"], c["gain_margin_db"]) for c in loop["phase_crossovers"]]
    computed_gain = [(c["frequency_hz"], c["phase_margin_deg"]) for c in loop["gain_crossovers"]]
    assert len(computed_phase) == len(expected_phase), (computed_phase, expected_phase)
    assert len(computed_gain) == len(expected_gain), (computed_gain, expected_gain)
    for (f, margin), (f_ref, margin_ref) in zip(computed_phase + computed_gain, expected_phase + expected_gain):
        assert f == pytest.approx(f_ref, rel=1e-9)
        assert margin == pytest.approx(margin_ref, abs=1e-8)
    # C1's loop leads at its low-frequency gain crossover: a negative (signed) phase margin.
    assert any(m < 0 for _, m in computed_gain), computed_gain


def test_a_loop_crossing_twice_lists_both_crossovers_in_the_text(cmfm_control, tmp_path):
    # L = 4 s / (s + 1)^2 crosses |L| = 1 twice (tests/control/test_numerics.cpp). As a plant and
    # a controller in a file: a lumped 1-body plant with the
    # force U and a displacement sensor: G = 1 / (m s^2 + d s + k), C = -4 k s / (s + 1)^2 gives
    # L = 4 k s / ((s + 1)^2 (m s^2 + d s + k)). With k = 1e6, d = 20, m = 1 the mass' mode (159 Hz,
    # |L| = 0.2 there) lies far above L's gain crossovers: L = 4 s / (s + 1)^2 (1 + O(w d / k))
    # there, |L| = 1 at w = 2 -+ sqrt(3) rad/s with angle L = +-60 deg.
    path = tmp_path / "twice.yaml"
    path.write_text("""cmfm_control: 1
actuation_hz: 10
plants:
  mass:
    lumped:
      bodies: {body: 1}
      springs: [{between: [floor, body], stiffness: 1e6, damping: 20}]
      forces: {U: {on: body, reaction: floor}}
      outputs: {x: {displacement: [body, floor]}}
transmissibility: {input: a0, output: x}
region_of_interest_hz: [5, 15]
frequency_range_hz: [0.01, 100]
strategies:
  - name: twice
    plant: mass
    feedback:
      - label: L
        measure: x
        actuate: U
        controller: [{transfer_function: {numerator: [-4e6, 0], denominator: [1, 2, 1]}}]
""")
    text = run(cmfm_control, path).stdout
    line = next(line for line in text.splitlines() if "loop L" in line)
    # Two gain crossovers with signed margins: the lead one (about -120 deg at 0.0426 Hz) and the lag
    # one (about +120 deg at 0.594 Hz); the spring's exact effect is below the 4 digits printed.
    low, high = (2 - math.sqrt(3)) / TWO_PI, (2 + math.sqrt(3)) / TWO_PI
    assert f"phase margin -120 deg at {low:.4g} Hz, 120 deg at {high:.4g} Hz" in line, line
    report = strategies_of(run(cmfm_control, path, "--json"))["twice"]["loops"][0]
    assert [round(c["phase_margin_deg"]) for c in report["gain_crossovers"]] == [-120, 120]


# ---- strategy names that would write the same CSV file --------------------------------------
@pytest.mark.parametrize("first, second", [("C2 + Ccor", "c2 + ccor"), ("a.b", "a_b"), ("Ref", "REF")])
def test_strategy_names_with_the_same_file_name_are_refused(cmfm_control, tmp_path, first, second):
    text = (EXAMPLES / "ch3_two_mass.yaml").read_text()
    text = text.replace("  - {name: reference, plant: reference}",
                        f"  - {{name: '{first}', plant: reference}}\n  - {{name: '{second}', plant: suspended}}")
    path = tmp_path / "twins.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    result = run(cmfm_control, path, "--csv", str(out), expect=2)
    line = line_of(text, f"name: '{second}'")
    first_line = line_of(text, f"name: '{first}'")
    column = text.splitlines()[line - 1].index(f"'{second}'") + 1
    assert result.stderr.startswith(f"{path}:{line}:{column}: error: "), result.stderr
    assert f"strategy '{first}' (line {first_line})" in result.stderr
    assert not out.exists()


# ---- library errors during an evaluation: at the loop in the file ----------------------------
def test_a_loop_that_is_not_well_posed_is_reported_at_the_loop(cmfm_control, tmp_path):
    # a1 = Fa / m1 + ...: the accelerometer has the feedthrough 1 / m1 from a force without coil
    # dynamics, and a gain m1 makes 1 - D K = 0: the loop has no solution (not well posed).
    path = tmp_path / "ill_posed.yaml"
    text = """cmfm_control: 1
parameters: {m1: 6.5}
actuation_hz: 87
plants:
  suspended:
    lumped:
      bodies: {casing: m1, tube: 5.2e-5}
      springs:
        - {between: [floor, casing], stiffness: 1.25e5, damping: 20}
        - {between: [casing, tube], stiffness: 3.6, damping: 9e-6}
      forces: {Fa: {on: casing, reaction: floor}}
      outputs: {a1: {acceleration: casing}, ycor: {displacement: [tube, casing]}}
transmissibility: {input: a0, output: ycor}
region_of_interest_hz: [82, 92]
strategies:
  - {name: passive, plant: suspended}
  - name: ill-posed
    plant: suspended
    feedback:
      - label: fine
        measure: a1
        actuate: Fa
        controller: [{gain: 1}]
      - label: K = m1
        measure: a1
        actuate: Fa
        controller: [{gain: m1 - 1}]
"""
    path.write_text(text)
    result = run(cmfm_control, path, expect=2)
    # After the first loop (K1 = 1) the feedthrough is d / (1 - K1 d), d = 1 / m1, and
    # K2 = m1 - K1 cancels it: 1 - K2 d / (1 - K1 d) = 0.
    line = line_of(text, "label: K = m1")
    assert result.stderr.startswith(f"{path}:{line}:9: error: strategy 'ill-posed', loop K = m1: "), result.stderr
    assert "not well posed" in result.stderr


def test_a_diverging_fxlms_run_is_a_numerical_failure_at_its_path(cmfm_control, tmp_path):
    # mu = 50 instead of 0.01: the adaptation diverges within 200 samples. Not bad input (exit 1),
    # but said at the feed-forward path of the strategy it belongs to.
    text = (EXAMPLES / "ch4_stage.yaml").read_text()
    assert text.count("step_size: 0.01") == 1
    text = text.replace("step_size: 0.01", "step_size: 50")
    path = tmp_path / "diverging.yaml"
    path.write_text(text)
    result = run(cmfm_control, path, expect=1)
    line = line_of(text, "label: FxLMS")
    assert result.stderr.startswith(f"{path}:{line}:9: error: strategy 'FxLMS + C2', feed-forward FxLMS: "), \
        result.stderr
    assert "diverged" in result.stderr


# ---- --set: the file's expressions, errors naming the option -----------------------------------
def test_set_takes_an_expression_of_the_parameters_above(cmfm_control):
    # m2 comes after m1 in ch3_two_mass.yaml, so its expression may use m1: the report must be the
    # same as with the product written out (muparser multiplies in double, as Python does).
    by_expression = run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", "--json", "--set", "m2=m1*8e-6")
    by_number = run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", "--json", "--set", f"m2={6.5 * 8e-6!r}")
    assert by_expression.stdout == by_number.stdout
    by_sqrt = run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", "--json", "--set", "k2=sqrt(12.96)")
    plain = run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", "--json")
    assert by_sqrt.stdout == plain.stdout  # sqrt(12.96) = 3.6, the file's k2


@pytest.mark.parametrize("setting, message", [
    ("m1=2*m2", "cannot evaluate '2*m2'"),           # m2 is defined after m1
    ("m1=abc", "cannot evaluate 'abc'"),
    ("m1=1/0", "is not finite"),
    ("nope=1", "the file has no parameter 'nope'"),
    ("m1=", "is not name=number"),
])
def test_a_bad_set_value_names_the_option(cmfm_control, setting, message):
    result = run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", "--set", setting, expect=2)
    assert result.stderr.startswith(f"error: --set {setting}: "), result.stderr
    assert message in result.stderr, result.stderr

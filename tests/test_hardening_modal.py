"""Hardening of the modal side (issue 13, sections 3 and 4): the default Coriolis accuracy, the
work limits of the options, the mechanism check's scale, degenerate mode pairs and outputs passed
as sensors.

Run:  python -m pytest -q tests/test_hardening_modal.py --cmfm build/apps/cmfm
"""
import json
import pathlib
import re
import subprocess

import pytest

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
EXAMPLES = ROOT / "examples"
WINDOW = EXAMPLES / "window_cmfm.yaml"
TWO_DOF = EXAMPLES / "two_dof.yaml"
BAD = HERE / "bad_models"


def run(cmfm, *args, timeout=120):
    """Runs cmfm with pipes (not a terminal) and returns (status, stdout, stderr) as text."""
    process = subprocess.run([cmfm, *map(str, args)], capture_output=True, timeout=timeout)
    return (process.returncode, process.stdout.decode("utf-8", "replace"), process.stderr.decode("utf-8", "replace"))


def coriolis_json(cmfm, *args):
    status, out, err = run(cmfm, "coriolis", *args, "--json")
    assert status == 0, err
    return json.loads(out), err


# A straight tube clamped at both ends (Euler-Bernoulli, no rotary inertia: its bending mass
# matrix is then (m_tube + m_fluid) times one fixed pattern), sensors at 0.1 L and 0.9 L along y,
# and a third along z at 0.9 L. The circular section makes bending in y and z degenerate.
TUBE = """cmfm_model: 1
parameters:
  L: 1.0
  D: 10e-3
  t: 1e-3
  rho: 1000
materials:
  steel: {E: 200e9, nu: 0.3, density: 7800}
sections:
  pipe: {outer_diameter: D, wall: t}
fluids:
  water: {density: rho, pressure: 0}
operating_point: {mass_flow: 1e-6}
tubes:
  pipe:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [L, 0, 0]]
    max_element_length: L/40
    theory: euler_bernoulli
    rotary_inertia: false
    ends: {inlet: fixed, outlet: fixed}
    points:
      a: {arc_length: 0.1*L}
      b: {arc_length: 0.9*L}
nodes:
  ground: [0, 0, -1]
casing:
  reference_point: [0, 0, 0]
  attach: [ground]
sensors:
  s1: {relative: [pipe.a, ground], direction: [0, 1, 0]}
  s2: {relative: [pipe.b, ground], direction: [0, 1, 0]}
  s2z: {relative: [pipe.b, ground], direction: [0, 0, 1]}
outputs:
  y_drv: {s1: 0.5, s2: 0.5}
"""


@pytest.fixture(scope="module")
def tube(tmp_path_factory):
    path = tmp_path_factory.mktemp("modal") / "tube.yaml"
    path.write_text(TUBE)
    return path


# ---------------------------------------------------------------------------------------------
# Default accuracy: the projection's time lag against the full sparse quadratic eigenproblem
# ---------------------------------------------------------------------------------------------

# Every example with two sensors, and the modes whose phase both sensors see (the window's modes 2
# and 4 move in its plane, the y sensors read 1e-13 of them). straight_pipe.yaml has a single sensor
# (no phase difference). At the examples' operating point (zero flow) the time lag comes from the
# probe flow (1e-6 kg/s) as the sensitivity dt / Phi.
CASES = [(WINDOW, mode) for mode in (1, 3, 5, 6)] + [(TWO_DOF, 1), (TWO_DOF, 2)]


@pytest.mark.parametrize("path,mode", CASES, ids=[f"{p.stem}-mode{m}" for p, m in CASES])
def test_default_time_lag_matches_the_sparse_solve(cmfm, path, mode):
    document, _ = coriolis_json(cmfm, path, "--mode", mode, "--sensors", "s1,s2", "--method", "both")
    projected = document["sensitivity_s_per_kg_s"]
    sparse = document["sparse"]["sensitivity_s_per_kg_s"]
    assert sparse != 0
    # The requirement: 1e-6 relative. The full sparse solve has no truncation; its own
    # error (Arnoldi tolerance 1e-10 on the eigenvector) is far below it. Measured: <= 5.2e-8
    # (window mode 4), 5e-5 before the correction vectors were on by default.
    assert abs(projected / sparse - 1) < 1e-6, (projected, sparse)
    # The basis used is reported.
    basis = document["basis"]
    assert basis["corrected_modes"] >= 1 and basis["correction_terms"] == 2
    assert basis["size"] == basis["undamped_modes"] + basis["correction_vectors"]


def test_default_prints_the_basis_it_used(cmfm):
    status, out, err = run(cmfm, "coriolis", WINDOW, "--mode", 3, "--sensors", "s1,s2", "--flow", "1e-5")
    assert status == 0, err
    assert re.search(r"projection on 20 undamped modes \+ \d+ correction vectors \(K\^-1 C1 v_i, "
                     r"K\^-1 M K\^-1 C1 v_i for modes 1-7\)", out), out


def test_correction_zero_is_the_plain_modal_basis(cmfm):
    # --correction 0 still gives the truncated modal basis (the old default), and it is measurably
    # worse than the default: this test fails if the default stops adding the vectors.
    plain, _ = coriolis_json(cmfm, WINDOW, "--mode", 3, "--sensors", "s1,s2", "--method", "both",
                             "--correction", 0)
    assert plain["basis"]["correction_vectors"] == 0
    assert abs(plain["time_lag_s"] / plain["sparse"]["time_lag_s"] - 1) > 1e-6


def test_euler_bernoulli_time_lag_does_not_depend_on_fluid_density(cmfm, tube):
    # Derivation (independent of the code): with no rotary inertia the bending matrices of a
    # straight tube are K = EI K^, M = m M^ (m = tube + fluid mass per length; the fluid adds
    # translational mass in the tube's pattern, docs/formulation.md 8.2), and C1 does not depend
    # on the density. To first order in the flow the mode v = v0 + Phi dv with
    # (K - w0^2 M) dv = -i w0 C1 v0, v0 = v^0 / sqrt(m), w0^2 = (EI / m) l^. Hence
    # dv / v0 = -i w0 / EI (K^ - l^ M^)^+ C1 v^0: the phase difference is proportional to w0 and
    # the time lag dphi / w0 does not depend on m, i.e. on the fluid density. The frequency does.
    lags, frequencies = [], []
    for density in (1, 1000, 10000):
        document, _ = coriolis_json(cmfm, tube, "--mode", 1, "--sensors", "s1,s2", "--set", f"rho={density}")
        lags.append(document["time_lag_s"])
        frequencies.append(document["frequency_hz"])
    # The frequency moves (sqrt of the mass ratio: 10000 kg/m3 more than doubles the mass).
    assert frequencies[0] / frequencies[2] > 1.5
    # 1e-6: the requirement; the flow 1e-6 kg/s keeps the centrifugal term (Phi / Phi_crit)^2
    # below 1e-10 even for the lightest fluid. Measured: 1e-10.
    for lag in lags[1:]:
        assert abs(lag / lags[0] - 1) < 1e-6, lags


# ---------------------------------------------------------------------------------------------
# Options beyond what the model or the eigensolver can do
# ---------------------------------------------------------------------------------------------

LIMITS = [
    (["coriolis", WINDOW, "--mode", 100000, "--sensors", "s1,s2"], "--mode 100000", 100),
    (["coriolis", WINDOW, "--mode", 1, "--count", 100000, "--sensors", "s1,s2"], "--count 100000", 100),
    (["coriolis", WINDOW, "--mode", 1, "--basis", 1000000, "--sensors", "s1,s2"], "--basis 1000000", 100),
    (["coriolis", WINDOW, "--mode", 1, "--correction", 500, "--sensors", "s1,s2"], "--correction 500", 20),
    (["coriolis", WINDOW, "--mode", 1, "--basis", 30, "--correction", 31, "--sensors", "s1,s2"],
     "--correction 31", 30),
    (["coriolis", TWO_DOF, "--mode", 3, "--sensors", "s1,s2"], "--mode 3", 2),
    (["sweep", WINDOW, "--flow", "0:1:3", "--count", 100000], "--count 100000", 100),
    (["sweep", WINDOW, "--flow", "0:1:3", "--mode", 100000, "--sensors", "s1,s2"], "--mode 100000", 100),
    (["sweep", WINDOW, "--flow", "0:1:3", "--basis", 1000000], "--basis 1000000", 100),
    (["modes", WINDOW, "--count", 100000], "--count 100000", 100),
]


@pytest.mark.parametrize("args,option,largest", LIMITS, ids=[" ".join(map(str, a[2:])) for a, _, _ in LIMITS])
def test_too_large_counts_are_refused_at_once(cmfm, args, option, largest):
    # "At once": before any eigensolve. The timeout is a hang guard, not a timing: solving for the
    # asked count took minutes before.
    status, out, err = run(cmfm, *args, timeout=60)
    assert status == 2, err
    assert out == ""
    assert f"error: {option}:" in err, err
    assert f"the largest allowed value is {largest}" in err, err


def test_the_bound_itself_is_accepted(cmfm):
    status, _, err = run(cmfm, "coriolis", TWO_DOF, "--mode", 2, "--count", 2, "--sensors", "s1,s2")
    assert status == 0, err


# ---------------------------------------------------------------------------------------------
# Outputs passed as sensors
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("names", ["y_act,y_cor", "s1,y_cor"])
def test_outputs_are_not_sensors(cmfm, names):
    status, out, err = run(cmfm, "coriolis", WINDOW, "--mode", 3, "--sensors", names)
    assert status == 2 and out == ""
    assert f"error: --sensors {names}:" in err, err
    assert "is a named output" in err and "sensors are: s1, s2" in err, err


def test_outputs_are_not_sensors_in_a_sweep(cmfm):
    status, out, err = run(cmfm, "sweep", WINDOW, "--flow", "0:1e-5:2", "--mode", 3, "--sensors", "y_act,s2")
    assert status == 2 and out == ""
    assert "'y_act' is a named output" in err, err


def test_an_output_is_refused_even_beside_a_sensor(cmfm, tube):
    status, _, err = run(cmfm, "coriolis", tube, "--mode", 1, "--sensors", "s1,y_drv")
    assert status == 2
    assert "'y_drv' is a named output" in err and "s1, s2, s2z" in err, err


# ---------------------------------------------------------------------------------------------
# Degenerate mode pairs (bending in y and z of a round straight tube)
# ---------------------------------------------------------------------------------------------

def test_degenerate_pair_same_direction_projection_and_sparse_agree(cmfm, tube):
    document, err = coriolis_json(cmfm, tube, "--mode", 1, "--sensors", "s1,s2", "--method", "both")
    assert "warning" not in err and "warnings" not in document
    assert document["degenerate"]["multiplicity"] == 2
    sparse = document["sparse"]
    # The sparse solve's members are arbitrary combinations of the y and z modes; with the
    # unseen (z) part removed, the Eq. 2.14 approximation agrees with the projection's as the
    # exact phases do. 1e-6: the default's accuracy; before, the sparse Eq. 2.14 was 5.5e-6 off
    # (a common phase of 2.6e-3 rad in both sensors). Measured: 3e-11.
    exact_p, exact_s = document["phase_difference_rad"], sparse["phase_difference_rad"]
    ratio_p = document["phase_difference_approximations_rad"]["eq_2_14_ratio"]
    ratio_s = sparse["phase_difference_approximations_rad"]["eq_2_14_ratio"]
    assert abs(exact_s / exact_p - 1) < 1e-6
    assert abs(ratio_s / ratio_p - 1) < 1e-6, (ratio_p, ratio_s)
    # The sensors' common phase is gone: Im(s1 + s2) is of the order of the Coriolis part only.
    for amplitudes in (document["sensor_amplitudes"], sparse["sensor_amplitudes"]):
        common = abs(amplitudes[0]["im"] + amplitudes[1]["im"])
        assert common < 1e-6 * abs(amplitudes[0]["re"]), amplitudes


def test_degenerate_pair_different_directions_warns(cmfm, tube):
    document, err = coriolis_json(cmfm, tube, "--mode", 1, "--sensors", "s1,s2z")
    assert "warning: mode 1 is degenerate" in err, err
    assert "two independent combinations" in err
    assert any("degenerate" in warning for warning in document["warnings"])
    status, out, err = run(cmfm, "coriolis", tube, "--mode", 1, "--sensors", "s1,s2z")
    assert status == 0 and "warning: mode 1 is degenerate" in err


def test_degenerate_pair_different_directions_refused_under_strict(cmfm, tube):
    status, out, err = run(cmfm, "coriolis", tube, "--mode", 1, "--sensors", "s1,s2z", "--strict")
    assert status == 2 and out == ""
    assert "error: --sensors s1,s2z:" in err and "degenerate" in err and "--strict" in err, err


# ---------------------------------------------------------------------------------------------
# The mechanism check: zero relative to the model's own scale
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("width", ["2", "5"])
def test_scaled_window_is_not_a_mechanism(cmfm, width):
    # At W = 2 m the lowest mode is 0.78 Hz (omega^2 = 24 rad^2/s^2); the old absolute threshold
    # (1e-13 max K_jj / M_jj = 219 rad^2/s^2) called it and three more zero.
    status, out, err = run(cmfm, "check", WINDOW, "--set", f"W={width}")
    assert status == 0, err
    status, out, err = run(cmfm, "modes", WINDOW, "--set", f"W={width}", "--count", 4, "--json")
    assert status == 0, err
    assert json.loads(out)["modes"][0]["frequency_hz"] > 0.1


def test_real_mechanism_is_still_reported_with_its_eigenvalues(cmfm):
    status, out, err = run(cmfm, "check", BAD / "mechanism_collinear_trusses.yaml")
    assert status == 2 and out == ""
    assert "1 zero-frequency modes" in err and "'pin' (ux,uy)" in err, err
    # The eigenvalue judged, in Hz and as omega^2 against its threshold.
    assert re.search(r"Hz \(omega\^2 = [-0-9.e+]+ < [-0-9.e+]+\)", err), err


def test_a_mesh_too_fine_is_a_numerical_failure_not_a_mechanism(cmfm, tmp_path):
    # 2e4 elements on a 1 m tube (50 um, 200 times shorter than the diameter): the lowest
    # eigenvalue's round-off grows like N^3.5 (570 round-offs at 1e4 elements, ~50 here), the
    # lowest mode comes out at 51.1 Hz instead of 52.04 Hz (Euler-Bernoulli with rotary inertia,
    # coarse mesh). It is no mechanism (a clamped straight tube), so it must not be called one;
    # the check stops with a numerical failure that asks for longer elements. (1e5 elements:
    # the same result in 30 s on a loaded 2-core machine, the lowest computed at 83.5 Hz.)
    text = TUBE.replace("max_element_length: L/40", "max_element_length: L/20000")
    path = tmp_path / "fine.yaml"
    path.write_text(text)
    status, out, err = run(cmfm, "check", path, timeout=300)
    assert status == 1, err
    assert "cannot be told from zero-energy modes" in err and "longer elements" in err, err
    assert "zero-frequency modes in a supported model" not in err

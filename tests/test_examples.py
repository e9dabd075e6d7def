"""Every example model file and the C++ example are run, and their output is checked against an
independent value."""
import json
import math
import subprocess
from pathlib import Path

import pytest
import yaml

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def modes(cmfm, name, *extra):
    result = subprocess.run([cmfm, "modes", str(EXAMPLES / name), "--json", *extra],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)["modes"]


def test_every_example_file_is_checked_here():
    # dual_u_tube.yaml: tests/test_mode_shapes_cli.py (against an independent solve).
    tested = {"window_cmfm.yaml", "two_dof.yaml", "straight_pipe.yaml", "dual_u_tube.yaml"}
    assert {p.name for p in EXAMPLES.glob("*.yaml")} == tested


@pytest.mark.parametrize("name", ["window_cmfm.yaml", "two_dof.yaml", "straight_pipe.yaml", "dual_u_tube.yaml"])
def test_example_checks_cleanly_in_strict_mode(cmfm, name):
    result = subprocess.run([cmfm, "check", str(EXAMPLES / name), "--strict"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "valid" in result.stdout


def test_window_modes_are_swing_in_plane_twist_near_table_2_1(cmfm):
    """Thesis Table 2.1 (model, air-filled): 39.7, 60.3, 87.0 Hz. The issue asks for the order
    swing, in-plane, twist and each within 10 %. The shape is identified by the effective modal
    mass: swing moves along y (and rocks about x), in-plane along x (about y), twist about z."""
    result = modes(cmfm, "window_cmfm.yaml", "--count", "3")
    expected = [(39.7, {"y", "Rx"}), (60.3, {"x", "Ry"}), (87.0, {"Rz"})]
    for mode, (frequency, directions) in zip(result, expected):
        assert abs(mode["frequency_hz"] / frequency - 1) < 0.10, mode
        assert mode["dominant_direction"] in directions, mode
        # The other directions are uncoupled by the window's symmetry (round-off only).
        largest = max(mode["effective_mass"].values())
        others = [v for k, v in mode["effective_mass"].items() if k not in directions]
        assert max(others) < 1e-9 * largest, mode


def test_two_dof_frequencies_match_eq_b13(cmfm):
    """Eq. B.13 (App. B) for a rigid tube on two springs: w1^2 = 2k / m_t and
    w2^2 = (k Lk^2 / 2) / (m_t L^2 / 12), m_t = (rho_s A + rho_f A_f) L. The model's only
    departures are the water in the two closure stubs (mass share 2 l_c / L = 1e-5 at most) and
    the wall's absent rotary inertia, so 1e-5 relative is the bound."""
    parameters = yaml.safe_load((EXAMPLES / "two_dof.yaml").read_text())["parameters"]
    values = {}
    for key, value in parameters.items():
        values[key] = value if isinstance(value, (int, float)) else eval(str(value), {}, dict(values))
    d = values["D"] - 2 * values["t"]
    wall_area = math.pi / 4 * (values["D"] ** 2 - d ** 2)
    bore = math.pi / 4 * d ** 2
    mass = (values["rho_s"] * wall_area + values["rho_f"] * bore) * values["L"]
    omega1 = math.sqrt(2 * values["k"] / mass)
    omega2 = math.sqrt(values["k"] * values["Lk"] ** 2 / 2 / (mass * values["L"] ** 2 / 12))
    result = modes(cmfm, "two_dof.yaml", "--flow", "0", "--count", "2")
    assert abs(result[0]["frequency_hz"] / (omega1 / (2 * math.pi)) - 1) < 1e-5
    assert abs(result[1]["frequency_hz"] / (omega2 / (2 * math.pi)) - 1) < 1e-5


def window_tube_modes_table(program, count):
    """The mode table the C++ example prints: per mode (f [Hz], {direction: effective mass})."""
    result = subprocess.run([program, str(count)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    directions = ["x", "y", "z", "Rx", "Ry", "Rz"]
    table = []
    for line in result.stdout.splitlines():
        fields = line.split()
        if len(fields) == 8 and fields[0].isdigit():
            table.append((float(fields[1]), dict(zip(directions, map(float, fields[2:])))))
    assert len(table) == count, result.stdout
    return table


def test_window_tube_modes_example_matches_the_model_file(cmfm, window_tube_modes):
    """examples/window_tube_modes.cpp builds the model of window_cmfm.yaml through the C++ API (the
    same dimensions, element sizes and nodes at the four transducer stations); the file is built by
    the loader from parameters and expressions. Same mesh, so the two differ only by the eigensolver's
    tolerance (Ritz values omega^2 to 1e-10 relative, ModalOptions::tolerance) and the printing:
    %.6f Hz rounds f >= 39 Hz by at most 1.3e-8 relative, %.6e masses by 5e-7. Tolerances: 1e-7 on
    frequencies, 1e-5 on the effective mass of the mode's dominant direction (the others are
    round-off, 1e-20 of it)."""
    count = 8
    example = window_tube_modes_table(window_tube_modes, count)
    reference = modes(cmfm, "window_cmfm.yaml", "--count", str(count))
    for (frequency, masses), mode in zip(example, reference):
        assert abs(frequency / mode["frequency_hz"] - 1) < 1e-7, (frequency, mode)
        dominant = mode["dominant_direction"]
        assert abs(masses[dominant] / mode["effective_mass"][dominant] - 1) < 1e-5, (masses, mode)


def test_window_tube_modes_example_matches_table_2_1(window_tube_modes):
    """Thesis Table 2.1 (model column, air-filled tube): swing 39.7 Hz, in-plane 60.3 Hz, twist 87.0 Hz.
    The window's size and W/H were chosen to fit the swing and twist frequencies (docs/examples.md),
    so those agree to the table's rounding (+-0.05 Hz, 0.13 % of 39.7) plus the fit's residual
    (-0.05 % for the swing): tolerance 0.2 %. The in-plane mode was not fitted: a plain inverted U
    has f_inplane/f_swing between 1.60 and 1.73 for every W/H from 0.9 to 1.5 and R/H from 0.03 to
    0.22 (docs/examples.md), above the printed 60.3/39.7 = 1.52 (the real instrument's loop hangs
    from central inlet and outlet tubes). So the ratio is checked against that range and the
    frequency within 10 % of the table (+7.3 % is the known gap). The shapes are identified by their
    effective masses: swing y and Rx, in-plane x and Ry, twist Rz."""
    (swing, swing_mass), (in_plane, in_plane_mass), (twist, twist_mass) = window_tube_modes_table(window_tube_modes, 3)
    assert abs(swing / 39.7 - 1) < 2e-3, swing
    assert abs(twist / 87.0 - 1) < 2e-3, twist
    assert 1.60 <= in_plane / swing <= 1.73, in_plane / swing
    assert abs(in_plane / 60.3 - 1) < 0.10, in_plane
    for masses, directions in [(swing_mass, {"y", "Rx"}), (in_plane_mass, {"x", "Ry"}), (twist_mass, {"Rz"})]:
        largest = max(masses.values())
        assert max(v for k, v in masses.items() if k not in directions) < 1e-9 * largest, masses

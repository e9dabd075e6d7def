"""Stability of the operating point in every cmfm command, and sweeps that start unstable or step
over an unstable window (issue 13, section 4).

The test case is the clamped-clamped straight pipe at mass ratio beta = m_f / (m_f + m_p) = 0.5,
in the dimensionless flow velocity of Paidoussis (vol. 1, Eq. 3.71 and section 3.4):

    u = U L sqrt(m_f / EI),  U = Phi / m_f   =>   Phi = u sqrt(m_f EI) / L,

m_f = rho_f A_f the fluid mass per length. Literature values for this pipe (conservative,
gyroscopic, no damping):
  - divergence of the first mode at u = 2 pi: the buckling load of a clamped-clamped column,
    m_f U^2 = 4 pi^2 EI / L^2 (closed form);
  - the second mode's stiffness goes through zero at u = 8.9868, the second buckling load
    (antisymmetric buckling of a clamped-clamped column, k = u the first positive root of
    tan(k/2) = k/2, computed below with scipy); between there and u = 9.29 the pipe is stable
    again, held by the Coriolis coupling alone;
  - coupled-mode (Paidoussis-Issid) flutter from u = 9.29 on (Paidoussis vol. 1, Fig. 3.15 and the
    figures quoted in issue 13), a value given to 3 digits.
Run: python -m pytest -q tests/test_hardening_stability.py --cmfm build/apps/cmfm
"""
import json
import math
import pathlib
import subprocess

import numpy as np
import pytest
from scipy import optimize

HERE = pathlib.Path(__file__).resolve().parent
EXAMPLE = HERE.parent / "examples" / "straight_pipe.yaml"

LENGTH, OUTER, WALL, YOUNG, STEEL_DENSITY = 1.0, 10e-3, 1e-3, 200e9, 7800.0
INNER = OUTER - 2 * WALL
INERTIA = math.pi / 64 * (OUTER**4 - INNER**4)
FLUID_AREA = math.pi / 4 * INNER**2
PIPE_AREA = math.pi / 4 * (OUTER**2 - INNER**2)
# beta = 0.5: the fluid's mass per length equals the pipe's.
FLUID_DENSITY = STEEL_DENSITY * PIPE_AREA / FLUID_AREA
FLUID_MASS = FLUID_DENSITY * FLUID_AREA

# The second buckling load of a clamped-clamped column: tan(k/2) = k/2, root between 2 pi and 3 pi.
SECOND_DIVERGENCE_U = optimize.brentq(lambda k: math.tan(k / 2) - k / 2, 2 * math.pi + 0.1, 3 * math.pi - 0.1)
FLUTTER_U = 9.29

# Tolerances. The model has 20 cubic (Hermite) elements, whose buckling loads converge as h^4:
# (pi/20)^4 ~ 6e-4 of the load at most for the second mode, half that in u = sqrt(load); the
# projection on 20 zero-flow modes adds less (the buckled shapes are smooth). 1e-3 in u covers
# both with margin and still fails for a wrong boundary condition (pinned: u = pi) or a wrong
# mass ratio in u (a factor sqrt 2). The flutter value is quoted to 3 digits: 0.5 %.
DIVERGENCE_TOLERANCE = 1e-3
FLUTTER_TOLERANCE = 5e-3


def flow(u):
    """The mass flow [kg/s] of the dimensionless velocity u."""
    return u * math.sqrt(FLUID_MASS * YOUNG * INERTIA) / LENGTH


def velocity(phi):
    return phi * LENGTH / math.sqrt(FLUID_MASS * YOUNG * INERTIA)


def pipe_model(directory, u=0.0):
    """The beta = 0.5 clamped pipe with its operating point at u, as a model file."""
    path = pathlib.Path(directory) / f"clamped_pipe_u{u:g}.yaml"
    path.write_text(f"""cmfm_model: 1
materials:
  steel: {{E: {YOUNG:.17g}, nu: 0.3, density: {STEEL_DENSITY:.17g}}}
sections:
  pipe: {{outer_diameter: {OUTER:.17g}, wall: {WALL:.17g}}}
fluids:
  heavy: {{density: {FLUID_DENSITY:.17g}, pressure: 0}}
operating_point: {{mass_flow: {flow(u):.17g}}}
damping: {{modal: {{Q: 1000}}}}
tubes:
  pipe:
    section: pipe
    material: steel
    fluid: heavy
    path: [[0, 0, 0], [{LENGTH:.17g}, 0, 0]]
    max_element_length: {LENGTH / 20:.17g}
    ends: {{inlet: fixed, outlet: fixed}}
    points:
      a: {{arc_length: {LENGTH / 4:.17g}}}
      b: {{arc_length: {3 * LENGTH / 4:.17g}}}
sensors:
  s1: {{relative: [pipe.a, casing], direction: [0, 1, 0]}}
  s2: {{relative: [pipe.b, casing], direction: [0, 1, 0]}}
""")
    return path


def run(cmfm, *args, timeout=60):
    process = subprocess.run([cmfm, *map(str, args)], capture_output=True, timeout=timeout)
    return process.returncode, process.stdout.decode(), process.stderr.decode()


def run_json(cmfm, *args):
    status, out, err = run(cmfm, *args, "--json")
    assert status == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    directory = tmp_path_factory.mktemp("stability")
    return {u: pipe_model(directory, u) for u in (0.0, 3.0, 7.0, 9.1)}


def test_mass_ratio_and_literature_values_are_what_the_tests_assume():
    assert FLUID_MASS / (FLUID_MASS + STEEL_DENSITY * PIPE_AREA) == pytest.approx(0.5, rel=1e-12)
    assert SECOND_DIVERGENCE_U == pytest.approx(8.9868, abs=1e-4)  # Timoshenko & Gere: 8.18 pi^2 EI/L^2


# --- sweeps --------------------------------------------------------------------------------


def test_two_point_sweep_over_the_window_finds_the_divergence_inside_the_step(cmfm, models):
    # Both ends are stable (u = 0, and u = 9.1 inside the gyroscopic window): the grid steps over
    # the whole divergence window 2 pi < u < 8.99; it must not say "none".
    doc = run_json(cmfm, "sweep", models[0.0], "--flow", f"0:{flow(9.1)!r}:2")
    assert [step["stable"] for step in doc["steps"]] == [True, True]
    critical = doc["critical"]
    assert critical is not None
    assert critical["kind"] == "divergence"
    assert critical["inside_step"] is True and critical["starts_unstable"] is False
    assert velocity(critical["mass_flow_kg_s"]) == pytest.approx(2 * math.pi, rel=DIVERGENCE_TOLERANCE)
    status, out, err = run(cmfm, "sweep", models[0.0], "--flow", f"0:{flow(9.1)!r}:2")
    assert status == 0, err
    assert "none in the swept range" not in out
    assert "inside a step" in out and "resolution:" in out


def test_fine_sweep_sees_the_window_and_the_restabilisation(cmfm, models):
    # Steps at u = 6.0, 6.1, ..., 9.6: unstable exactly between the two divergences, stable
    # again up to the flutter, unstable after.
    us = np.linspace(6.0, 9.6, 37)
    doc = run_json(cmfm, "sweep", models[0.0], "--flow", f"{flow(6.0)!r}:{flow(9.6)!r}:37")
    stable = np.array([step["stable"] for step in doc["steps"]])
    # Grid points farther than the tolerance from a boundary: the expected verdict.
    margin = 0.02
    expected_unstable = ((us > 2 * math.pi + margin) & (us < SECOND_DIVERGENCE_U - margin)) | (us > FLUTTER_U + margin)
    clear = (np.abs(us - 2 * math.pi) > margin) & (np.abs(us - SECOND_DIVERGENCE_U) > margin) & (np.abs(us - FLUTTER_U) > margin)
    assert np.array_equal(~stable[clear], expected_unstable[clear])
    # The unstable steps carry their eigenvalues: divergence (real) in the window, flutter after.
    for u, step in zip(us, doc["steps"]):
        if step["stable"]:
            assert step["unstable_eigenvalues"] == []
            continue
        kinds = {e["kind"] for e in step["unstable_eigenvalues"]}
        assert all(e["growth_rate_1_s"] > 0 for e in step["unstable_eigenvalues"])
        if u < SECOND_DIVERGENCE_U - margin:
            assert kinds == {"divergence"}
        elif u > FLUTTER_U + margin:
            assert "flutter" in kinds


def test_sweep_from_the_gyroscopic_window_finds_coupled_mode_flutter(cmfm, models):
    doc = run_json(cmfm, "sweep", models[0.0], "--flow", f"{flow(9.0)!r}:{flow(9.6)!r}:4")
    critical = doc["critical"]
    assert critical["kind"] == "flutter" and critical["starts_unstable"] is False
    assert velocity(critical["mass_flow_kg_s"]) == pytest.approx(FLUTTER_U, rel=FLUTTER_TOLERANCE)
    assert critical["frequency_hz"] > 0


def test_sweep_that_starts_unstable_says_so(cmfm, models):
    args = ("sweep", models[0.0], "--flow", f"{flow(7.0)!r}:{flow(8.0)!r}:3")
    doc = run_json(cmfm, *args)
    assert doc["critical"]["starts_unstable"] is True
    assert doc["critical"]["mass_flow_kg_s"] == pytest.approx(flow(7.0), rel=1e-12)
    status, out, err = run(cmfm, *args)
    assert status == 0, err
    assert "starts unstable" in out and "below the swept range" in out
    assert "critical: divergence at" not in out


def test_sweep_below_the_critical_flow_finds_none_and_states_its_resolution(cmfm, models):
    doc = run_json(cmfm, "sweep", models[0.0], "--flow", f"0:{flow(6.0)!r}:4")
    assert doc["critical"] is None
    assert all(step["stable"] for step in doc["steps"])
    assert "flutter window narrower than the step" in doc["resolution"]


# --- every command at an operating point ------------------------------------------------------

# The projection lists every eigenvalue with Im s >= 0: at u = 7 the diverged pair of each bending
# plane gives two real ones (s = +-96 rad/s), modes 1-4, with no frequency and so no phase
# difference; mode 5 oscillates. The sparse solve lists the modes nearest the undamped target.
COMMANDS = {
    "check": [],
    "modes": [],
    "coriolis": ["--mode", "5", "--sensors", "s1,s2", "--count", "6"],
    "coriolis-sparse": ["--mode", "1", "--sensors", "s1,s2", "--count", "4", "--method", "sparse"],
    "statespace": ["--inputs", "a0.y", "--outputs", "s1", "-o", "OUT.json"],
    "frf": ["--in", "a0.y", "--out", "s1", "--f", "10:100:3", "--method", "both"],
    "percussion": [],
}


def command_args(name, model, tmp_path):
    command = name.split("-")[0]
    extra = [str(tmp_path / "out.json") if a == "OUT.json" else a for a in COMMANDS[name]]
    return [command, model, *extra]


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_command_reports_a_stable_point_as_stable(cmfm, models, tmp_path, name):
    doc = run_json(cmfm, *command_args(name, models[3.0], tmp_path))
    assert doc["stable"] is True
    assert doc["stability"]["stable"] is True
    assert doc["stability"]["unstable_eigenvalues"] == []
    assert doc["stability"]["stiffness_positive_definite"] is True
    status, out, err = run(cmfm, *command_args(name, models[3.0], tmp_path), "--strict")
    assert status == 0, err


def independent_spectrum(u, elements=20):
    """Eigenvalues s [rad/s] of the clamped-clamped pipe of Paidoussis' equation
        EI w'''' + m_f U^2 w'' + 2 m_f U dw'/dt + (m_f + m_p) d2w/dt2 = 0
    (no damping) on `elements` Hermite cubic elements of its own, by Gauss quadrature: the
    weak form K - m_f U^2 Kg + s G + s^2 M with Kg = int N'^T N' (the w'' term integrated by
    parts; fixed ends), G = 2 m_f U int N^T N', M = (m_f + m_p) int N^T N."""
    h = LENGTH / elements
    points, weights = np.polynomial.legendre.leggauss(4)  # exact for the degree-6 products
    weights = weights * h / 2
    t = (points + 1) / 2
    shape = np.array([1 - 3 * t**2 + 2 * t**3, h * (t - 2 * t**2 + t**3), 3 * t**2 - 2 * t**3, h * (t**3 - t**2)])
    slope = np.array([(-6 * t + 6 * t**2) / h, 1 - 4 * t + 3 * t**2, (6 * t - 6 * t**2) / h, 3 * t**2 - 2 * t])
    curvature = np.array([(-6 + 12 * t) / h**2, (-4 + 6 * t) / h, (6 - 12 * t) / h**2, (6 * t - 2) / h])

    def integral(a, b):
        return (a * weights) @ b.T

    n = 2 * (elements + 1)
    K, Kg, G, M = (np.zeros((n, n)) for _ in range(4))
    for e in range(elements):
        dofs = slice(2 * e, 2 * e + 4)
        K[dofs, dofs] += YOUNG * INERTIA * integral(curvature, curvature)
        Kg[dofs, dofs] += integral(slope, slope)
        G[dofs, dofs] += integral(shape, slope)
        M[dofs, dofs] += (FLUID_MASS + STEEL_DENSITY * PIPE_AREA) * integral(shape, shape)
    free = np.r_[2:n - 2]  # both ends clamped: w = w' = 0
    speed = u * math.sqrt(YOUNG * INERTIA / FLUID_MASS) / LENGTH
    stiffness = (K - FLUID_MASS * speed**2 * Kg)[np.ix_(free, free)]
    gyroscopic = (2 * FLUID_MASS * speed * G)[np.ix_(free, free)]
    mass = M[np.ix_(free, free)]
    m = len(free)
    companion = np.block([[np.zeros((m, m)), np.eye(m)],
                          [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, gyroscopic)]])
    return np.linalg.eigvals(companion)


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_command_says_when_the_point_is_beyond_divergence(cmfm, models, tmp_path, name):
    args = command_args(name, models[7.0], tmp_path)
    doc = run_json(cmfm, *args)
    assert doc["stable"] is False
    stability = doc["stability"]
    assert stability["stable"] is False and stability["stiffness_positive_definite"] is False
    unstable = stability["unstable_eigenvalues"]
    assert unstable and unstable[0]["kind"] == "divergence"
    assert unstable[0]["growth_rate_1_s"] > 0 and unstable[0]["re"] == unstable[0]["growth_rate_1_s"]
    assert unstable[0]["im"] == 0 and unstable[0]["frequency_hz"] == 0
    status, out, err = run(cmfm, *args)
    assert status == 0, err
    assert "stability: UNSTABLE, beyond divergence" in out
    # --strict: a numerical failure (exit 1) with the reason, and nothing written.
    (tmp_path / "out.json").unlink(missing_ok=True)
    status, out, err = run(cmfm, *args, "--strict")
    assert status == 1, (out, err)
    assert "is unstable (--strict): divergence" in err and "lower the mass flow" in err
    assert not (tmp_path / "out.json").exists()


def test_unstable_eigenvalue_matches_an_independent_finite_element_model(cmfm, models, tmp_path):
    # At u = 7 (11 % past the first divergence) one real root s > 0 per bending plane. cmfm
    # coriolis (no --modal-damping: undamped, as the independent model) projects on 20 zero-flow
    # modes; its own model and this one are both 20 Hermite elements, so they differ by the
    # projection (a smooth buckled shape, captured to ~1e-4 by 20 modes) and cmfm's tube element
    # (shear and rotary inertia, O((r/L)^2) = 1e-5 here). Tolerance 2e-3.
    reference = independent_spectrum(7.0)
    assert np.sum(reference.real > 1e-6 * np.abs(reference).max()) == 1
    expected = reference.real.max()
    doc = run_json(cmfm, *command_args("coriolis", models[7.0], tmp_path))
    unstable = doc["stability"]["unstable_eigenvalues"]
    # A straight pipe bends in two planes alike: the root is there twice.
    assert len(unstable) == 2
    for eigenvalue in unstable:
        assert eigenvalue["growth_rate_1_s"] == pytest.approx(expected, rel=2e-3)
    # The state matrix A of cmfm statespace has modal damping Q = 1000 (zeta = 5e-4) on top: it
    # moves a real root of this size (~0.5 omega_1) by ~zeta omega_1, well inside 1 %.
    statespace = run_json(cmfm, *command_args("statespace", models[7.0], tmp_path))["stability"]
    assert statespace["unstable_eigenvalues"][0]["growth_rate_1_s"] == pytest.approx(expected, rel=1e-2)


def test_independent_model_reproduces_the_literature_values():
    # The reference model itself, against the closed forms: stable below 2 pi, one diverged root
    # above, stable again in the gyroscopic window, flutter (a complex pair) past 9.29.
    def unstable(u):
        s = independent_spectrum(u)
        return s[s.real > 1e-6 * np.abs(s).max()]
    assert len(unstable(2 * math.pi * 0.999)) == 0 and len(unstable(2 * math.pi * 1.001)) == 1
    assert len(unstable(SECOND_DIVERGENCE_U - 0.01)) == 1 and len(unstable(SECOND_DIVERGENCE_U + 0.01)) == 0
    assert len(unstable(FLUTTER_U - 0.02)) == 0
    beyond = unstable(FLUTTER_U + 0.02)
    assert len(beyond) == 2 and np.all(np.abs(beyond.imag) > 0)


def test_gyroscopically_stabilised_point_is_stable_but_its_stiffness_is_not(cmfm, models, tmp_path):
    doc = run_json(cmfm, *command_args("coriolis", models[9.1], tmp_path))
    assert doc["stable"] is True
    assert doc["stability"]["stiffness_positive_definite"] is False
    status, out, err = run(cmfm, *command_args("coriolis", models[9.1], tmp_path))
    assert "Kelvin-Tait-Chetaev" in out


def test_modes_marks_the_diverged_modes(cmfm, models):
    doc = run_json(cmfm, "modes", models[7.0], "--count", "4")
    diverged = [mode for mode in doc["modes"] if mode["diverged"]]
    # The first mode of each bending plane (u = 7 is below the second divergence, 8.99).
    assert len(diverged) == 2
    assert all(mode["omega_squared"] < 0 and mode["frequency_hz"] < 0 for mode in diverged)
    assert all(not mode["diverged"] and mode["omega_squared"] > 0 for mode in doc["modes"][2:])
    status, out, err = run(cmfm, "modes", models[7.0], "--count", "4")
    assert "diverged (omega^2 < 0)" in out


def test_frf_labels_each_response_with_its_own_damping(cmfm, models, tmp_path):
    doc = run_json(cmfm, *command_args("frf", models[3.0], tmp_path))
    assert doc["damping"]["reduced"].startswith("modal, Q = 1000")
    assert doc["damping"]["full"].startswith("assembled")
    only_full = run_json(cmfm, "frf", models[3.0], "--in", "a0.y", "--out", "s1", "--f", "10:100:3", "--method", "full")
    assert list(only_full["damping"]) == ["full"]


def test_stable_example_is_stable(cmfm):
    doc = run_json(cmfm, "modes", EXAMPLE)
    assert doc["stable"] is True and doc["stability"]["stiffness_positive_definite"] is True


def test_statespace_mat_file_carries_the_verdict(cmfm, models, tmp_path):
    from scipy import io
    for u, expected in ((3.0, 1.0), (7.0, 0.0)):
        path = tmp_path / f"u{u:g}.mat"
        status, out, err = run(cmfm, "statespace", models[u], "--inputs", "a0.y", "--outputs", "s1", "-o", path)
        assert status == 0, err
        assert io.loadmat(path)["stable"][0, 0] == expected

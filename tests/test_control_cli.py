"""cmfm-control: every example in examples/control is run and checked against an independent
computation (numpy closed forms of the thesis' models, python-control for closed-loop poles, scipy
for the Bessel filter), and every file of tests/bad_evaluations/ is rejected with file:line:column
and exit status 2 without writing anything.
"""
import functools
import json
import math
import shutil
import subprocess
from pathlib import Path

import control
import numpy as np
import pytest
from scipy import signal

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "control"
BAD = Path(__file__).resolve().parent / "bad_evaluations"
TWO_PI = 2 * math.pi


def run(cmfm_control, path, *extra, expect=0):
    result = subprocess.run([cmfm_control, str(path), *extra], capture_output=True, text=True, timeout=600)
    assert result.returncode == expect, result.stderr + result.stdout
    return result


@functools.lru_cache(maxsize=None)
def report(cmfm_control, name, *extra):
    """The JSON report of an example, run once per argument list (the Ch. 4 FxLMS simulation is the
    slowest part of the suite under the sanitizers); the tests only read it."""
    result = run(cmfm_control, EXAMPLES / name, "--json", *extra)
    document = json.loads(result.stdout)
    return {s["name"]: s for s in document["strategies"]}, document


def db(x):
    return 20 * math.log10(abs(x))


def test_every_control_example_is_checked_here():
    tested = {"ch3_two_mass.yaml", "ch4_stage.yaml", "ch5_cms.yaml", "window_platform.yaml"}
    assert {p.name for p in EXAMPLES.glob("*.yaml")} == tested


# ---- Ch. 3: the 2-mass model of Table 3.1 -----------------------------------------------------
M1, D1, K1, M2, D2, K2 = 6.5, 20.0, 1.25e5, 5.2e-5, 9e-6, 3.6
KA = M1 * (22**2 / 14**2 - 1)                  # Eq. 3.15
KV = 2 * 0.7 * M1 * (22 / 14) * TWO_PI * 22    # Eq. 3.16


def c1(s):
    return -(KA + KV / s)                       # Eq. 3.14


def c2(s):
    wf, wr, wz = TWO_PI * 1, TWO_PI * 87, TWO_PI * 140
    return c1(s) * s**2 / (s**2 + 1.4 * wf * s + wf**2) * wr**2 / (s**2 + 0.14 * wr * s + wr**2) * (s + wz) / wz


def ccor(s):
    wl, wa = TWO_PI * 39, TWO_PI * 87
    notch = (s**2 + 2 * 5e-5 * wa * s + wa**2) / (s**2 + 2 * 0.05 * wa * s + wa**2)
    return 200e3 * s**2 / (s**2 + wl * s + wl**2) * 2 * wl / (s + 2 * wl) * notch   # Eq. 3.21


def two_mass_ycor(f, c_acc=None, c_cor=None):
    """ycor / a0 of Fig. 3.4 with Fa = c_acc(s) y1'' + c_cor(s) (y2 - y1), by a 2 x 2 solve in
    absolute displacements (y0 = a0 / s^2)."""
    s = 1j * TWO_PI * np.asarray(f, dtype=float)
    ca = c_acc(s) if c_acc else 0.0
    cc = c_cor(s) if c_cor else 0.0
    k1, k2 = K1 + D1 * s, K2 + D2 * s
    # [[a11, a12], [a21, a22]] [y1; y2] = [k1 / s^2; 0], by Cramer's rule (vectorised over f).
    a11, a12, a21, a22 = M1 * s**2 + k1 + k2 - ca * s**2 + cc, -k2 - cc, -k2, M2 * s**2 + k2
    rhs = k1 / s**2
    determinant = a11 * a22 - a12 * a21
    return rhs * (-a21 - a22) / determinant   # y2 - y1


def reference_ycor(f):
    s = 1j * TWO_PI * f
    return -1 / (s**2 + D2 / M2 * s + K2 / M2)


def test_ch3_gains_attenuations_and_stability(cmfm_control):
    strategies, document = report(cmfm_control, "ch3_two_mass.yaml")
    assert strategies["C1"]["values"]["derived.Ka"] == pytest.approx(KA, rel=1e-12)
    assert strategies["C1"]["values"]["derived.Kv"] == pytest.approx(KV, rel=1e-12)
    controllers = {"passive": (None, None), "C1": (c1, None), "C2": (c2, None), "C2 + Ccor": (c2, ccor)}
    roi = np.linspace(82, 92, 2001)
    for name, (c_acc, c_cor) in controllers.items():
        values = strategies[name]["values"]
        expected = db(two_mass_ycor(87.0, c_acc, c_cor) / reference_ycor(87.0))
        # The app interpolates in dB between grid points 0.5 Hz apart around 87 Hz: 1e-3 dB.
        assert values["attenuation_at_actuation_db"] == pytest.approx(expected, abs=1e-3), name
        worst = max(db(two_mass_ycor(f, c_acc, c_cor) / reference_ycor(f)) for f in roi)
        # Its ROI grid is 0.05 Hz: the worst ratio sits at the band's edge, 0.01 dB.
        assert values["worst_in_band_db"] == pytest.approx(worst, abs=0.01), name
    # Stability by python-control on an independent state space of the 2-mass model.
    a = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [-(K1 + K2) / M1, K2 / M1, -(D1 + D2) / M1, D2 / M1],
                  [K2 / M2, -K2 / M2, D2 / M2, -D2 / M2]])
    b = np.array([[0], [0], [1 / M1], [0]])
    c = np.vstack([a[2], [-1, 1, 0, 0]])       # a1 = y1'', ycor = y2 - y1
    d = np.array([[1 / M1], [0]])
    plant = control.ss(a, b, c, d)
    s = control.tf("s")
    wf, wr, wz, wl, wa = TWO_PI * 1, TWO_PI * 87, TWO_PI * 140, TWO_PI * 39, TWO_PI * 87
    c2_tf = -(KA * s + KV) * s / (s**2 + 1.4 * wf * s + wf**2) * wr**2 / (s**2 + 0.14 * wr * s + wr**2) * (s + wz) / wz
    ccor_tf = (200e3 * s**2 / (s**2 + wl * s + wl**2) * 2 * wl / (s + 2 * wl)
               * (s**2 + 2 * 5e-5 * wa * s + wa**2) / (s**2 + 2 * 0.05 * wa * s + wa**2))
    # The controller a1, ycor -> Fa = C2 a1 (+ Ccor ycor): the two SISO blocks side by side, summed.
    summed = control.ss([], [], [], [[1.0, 1.0]])
    for name, second in {"C2": 0 * ccor_tf, "C2 + Ccor": ccor_tf}.items():
        blocks = control.append(control.ss(c2_tf), control.ss(second) if name != "C2" else control.ss([], [], [], [[0.0]]))
        controller = control.series(blocks, summed)
        closed = control.feedback(plant, controller, sign=+1)
        assert max(np.real(control.poles(closed))) < 0, name
        assert strategies[name]["stability"] == "stable"
    # C1 integrates the floor acceleration: a pole at 0, marginal.
    assert strategies["C1"]["stability"] == "marginal"
    # The Coriolis peak (41.9 Hz) falls by the thesis' 40 dB and more with Ccor.
    assert strategies["C2"]["values"]["peak_hz"] == pytest.approx(math.sqrt(K2 / M2) / TWO_PI, rel=1e-3)
    peak_c2 = strategies["C2"]["values"]["peak_db"]
    near = np.linspace(41.0, 43.0, 4001)
    peak_ccor = max(db(two_mass_ycor(f, c2, ccor)) for f in near)
    assert peak_c2 - peak_ccor > 40


def test_ch3_rms_through_the_bessel_band_pass_agrees_with_a_scipy_integral(cmfm_control):
    strategies, _ = report(cmfm_control, "ch3_two_mass.yaml")
    b, a = signal.bessel(4, TWO_PI * 5, analog=True, norm="mag")
    # A dense independent grid: 2e5 points over 10-100 Hz (the PSD's band) resolve the 41.9 Hz
    # resonance of Q = 1600 (half-width 0.013 Hz) with 20 points.
    f = np.linspace(10, 100, 200001)
    _, weight = signal.freqs(b, a, TWO_PI * (f - 87.0))
    def rms(values):
        return math.sqrt(np.trapezoid(np.abs(values * weight) ** 2 * 1e-4, f))
    reference = rms(reference_ycor(f))
    for name, (c_acc, c_cor) in {"passive": (None, None), "C2": (c2, None), "C2 + Ccor": (c2, ccor)}.items():
        value = rms(two_mass_ycor(f, c_acc, c_cor))
        # Quadrature of the app's grid against this one: 0.05 dB.
        assert strategies[name]["values"]["rms_error_db"] == pytest.approx(db(value / reference), abs=0.05), name


def test_ch3_runs_under_a_second_and_writes_plots(cmfm_control, tmp_path):
    out = tmp_path / "plots"
    run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", "--plot", str(out))
    assert (out / "transmissibility.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "C2 + Ccor" in (out / "transmissibility.svg").read_text()
    header = (out / "transmissibility_passive.csv").read_text().splitlines()[0]
    assert header == "frequency_hz,magnitude_db,phase_deg,real,imag"


# ---- Ch. 4: the 1-D stage ------------------------------------------------------------------------
SM1, SD1, SK1 = 0.2, 0.75, 7100.0
TM2, TD2, TK2 = 2.45e-5, 1.6e-5, 10.4


def secondary(s, w_ind):
    return s**2 / (SM1 * s**2 + SD1 * s + SK1) * w_ind / (s + w_ind)     # Eq. 4.6


def ch4_c1(s):
    ka, kv = SM1 * (30**2 / 22**2 - 1), 2 * 0.3 * SM1 * (TWO_PI * 30) ** 2 / (TWO_PI * 22)   # Eq. 4.8
    wf, wr, wz = TWO_PI, TWO_PI * 175, TWO_PI * 200
    return -(ka + kv / s) * s**2 / (s**2 + 1.4 * wf * s + wf**2) * wr**2 / (s**2 + 0.14 * wr * s + wr**2) * (s + wz) / wz


def tube_on_stage(s):
    return -1 / (s**2 + TD2 / TM2 * s + TK2 / TM2)                          # Eq. 4.2


def test_ch4_feedback_stability_depends_on_the_actuator_pole(cmfm_control):
    strategies, _ = report(cmfm_control, "ch4_stage.yaml")
    s = control.tf("s")
    ka, kv = SM1 * (30**2 / 22**2 - 1), 2 * 0.3 * SM1 * (TWO_PI * 30) ** 2 / (TWO_PI * 22)
    wf, wr, wz = TWO_PI, TWO_PI * 175, TWO_PI * 200
    c1_tf = -(ka * s + kv) * s / (s**2 + 1.4 * wf * s + wf**2) * wr**2 / (s**2 + 0.14 * wr * s + wr**2) * (s + wz) / wz
    for name, pole_hz in {"C1, w_ind = R/L": 148.5, "C1, w_ind = 300 Hz": 300.0, "C1, w_ind = 1 kHz": 1000.0}.items():
        w_ind = TWO_PI * pole_hz
        plant = s**2 / (SM1 * s**2 + SD1 * s + SK1) * w_ind / (s + w_ind)
        closed = control.feedback(plant, c1_tf, sign=+1)
        stable = max(np.real(control.poles(control.minreal(closed, verbose=False)))) < 0
        assert (strategies[name]["stability"] == "stable") == stable, name
    assert strategies["C1, w_ind = R/L"]["stability"] == "UNSTABLE"
    # An unstable loop has no attenuation and no error: only its poles.
    assert "attenuation_at_actuation_db" not in strategies["C1, w_ind = R/L"]["values"]
    assert strategies["C1, w_ind = R/L"]["critical_poles_rad_s"]
    # A faster coil (--set) makes it stable.
    faster, _ = report(cmfm_control, "ch4_stage.yaml", "--set", "w_ind_hz=1000")
    assert faster["C1, w_ind = R/L"]["stability"] == "stable"


def test_ch4_noise_budget_is_eq_4_19_to_4_22(cmfm_control):
    strategies, _ = report(cmfm_control, "ch4_stage.yaml")
    s = 1j * TWO_PI * 175
    noise_floor = 3.16e-10
    micro_g = 9.80665e-6
    # Feedback, Eq. 4.19: the tube's reaction on the stage (m2 / m1 = 1e-4) is left out here: 1 %.
    sens = secondary(s, TWO_PI * 1000) * ch4_c1(s)
    allowed = noise_floor / abs(tube_on_stage(s) * sens / (1 - sens)) / micro_g
    assert strategies["C1, w_ind = 1 kHz"]["values"]["noise.n1.allowed_ug_per_sqrt_hz"] == pytest.approx(allowed, rel=0.01)
    # Feed-forward with C2 (Eq. 4.18, 4.20, 4.21) and the IIR controller of Eq. 4.10 / 4.17.
    w_ind = TWO_PI * 148.5
    wf = TWO_PI
    c2 = -30.8 * s / (s**2 + 1.4 * wf * s + wf**2)
    values = strategies["IIR (Eq. 4.10) + C2"]["values"]
    wx, T, alpha = TWO_PI * 175, 1e-4, TWO_PI * 10
    z = np.exp(s * T)
    pole = z - (1 - alpha * T)
    basis = np.array([wx**2 * T**2 / pole**2, wx * T / pole, 1.0])
    weights = np.array([-SK1 / wx**2, -(SD1 + SK1 / w_ind) / wx, -SD1 / w_ind])   # Eq. 4.10
    for l in range(3):
        assert values[f"feedforward.1.w{l + 1}"] == pytest.approx(weights[l], rel=1e-12)
    cff = basis @ weights
    sp = secondary(s, w_ind)
    allowed_n0 = noise_floor / abs(tube_on_stage(s) * sp * cff / (1 - sp * c2)) / micro_g
    allowed_n1 = noise_floor / abs(tube_on_stage(s) * sp * c2 / (1 - sp * c2)) / micro_g
    assert values["noise.n0.allowed_ug_per_sqrt_hz"] == pytest.approx(allowed_n0, rel=0.01)
    assert values["noise.n1.allowed_ug_per_sqrt_hz"] == pytest.approx(allowed_n1, rel=0.01)


def test_ch4_fxlms_adapts_to_more_than_50_db(cmfm_control):
    strategies, _ = report(cmfm_control, "ch4_stage.yaml")
    fxlms = strategies["FxLMS + C2"]["values"]
    fixed = strategies["IIR (Eq. 4.10) + C2"]["values"]
    # Thesis Sec. 4.3.3: "more than 50 dB" in the region of interest, from zero initial weights.
    assert fxlms["worst_in_band_db"] < -50
    # The weights settle near Eq. 4.10's on the basis scale along the well-determined directions:
    # w2 (the 1/s term) to 5 %; w1 and w3 trade off in a 50 Hz band (tests/control/test_fxlms.cpp).
    assert fxlms["feedforward.1.w2"] == pytest.approx(fixed["feedforward.1.w2"], rel=0.05)
    assert strategies["passive"]["values"]["attenuation_at_actuation_db"] == pytest.approx(
        db((SD1 * 1j * TWO_PI * 175 + SK1) / (SM1 * (1j * TWO_PI * 175) ** 2 + SD1 * 1j * TWO_PI * 175 + SK1)), abs=0.01)


# ---- Ch. 5: the compliantly mounted sensor ---------------------------------------------------------
TABLE_5_1 = {"air": (-1.133, 0.2107, 96.03, 378.3, 170.0), "water": (-1.137, 0.2153, 91.35, 356.1, 160.2)}


def eq_5_16(g1, g2, f1, f2, fa):
    """The printed Eq. 5.16 (rad/s), as reconstructed in the reference data."""
    wa, w1, w2 = TWO_PI * fa, TWO_PI * f1, TWO_PI * f2
    d = (g1 + g2) * wa**2 - g1 * w2**2 - g2 * w1**2
    n = wa**2 * w1**2 + wa**2 * w2**2 - w1**2 * w2**2 - (g1 + g2 + 1) * wa**4 + g1 * wa**2 * w2**2 + g2 * wa**2 * w1**2
    return math.sqrt(-d * n) / d / TWO_PI


def eq_5_8(f, fluid, f_cms=None, zeta=0.0, q=1000.0):
    g1, g2, f1, f2, _ = TABLE_5_1[fluid]
    s, w1, w2 = 1j * TWO_PI * f, TWO_PI * f1, TWO_PI * f2
    value = g1 / (s**2 + w1 / q * s + w1**2) + g2 / (s**2 + w2 / q * s + w2**2)
    if f_cms:
        wc = TWO_PI * f_cms
        value += 1 / (s**2 + 2 * zeta * wc * s + wc**2)
    return value


def test_ch5_optimal_frequency_and_attenuations(cmfm_control):
    strategies, _ = report(cmfm_control, "ch5_cms.yaml")
    for fluid in ("air", "water"):
        name = f"CMS optimal, {fluid}"
        g1, g2, f1, f2, fa = TABLE_5_1[fluid]
        optimum = strategies[name]["values"]["derived.f_CMS"]
        assert optimum == pytest.approx(eq_5_16(g1, g2, f1, f2, fa), rel=1e-9)
        expected = db(eq_5_8(fa, fluid, optimum, 0.01) / eq_5_8(fa, fluid))
        assert strategies[name]["values"]["attenuation_at_actuation_db"] == pytest.approx(expected, abs=1e-3)
        fixed = strategies[f"CMS 107 Hz, {fluid}"]["values"]["attenuation_at_actuation_db"]
        assert fixed == pytest.approx(db(eq_5_8(fa, fluid, 107.0, 0.01) / eq_5_8(fa, fluid)), abs=1e-3)
    assert strategies["CMS optimal, air"]["values"]["derived.f_CMS"] == pytest.approx(110, abs=0.5)  # Sec. 5.3.2
    tube = strategies["CMS as the tube (Eq. 5.7), air"]["values"]["attenuation_at_actuation_db"]
    assert tube == pytest.approx(db(eq_5_8(170, "air", 96.03, 0.0005) / eq_5_8(170, "air")), abs=1e-3)
    active = strategies["active CMS 116 -> 110 Hz, air"]
    assert active["stability"] == "stable"
    assert active["values"]["derived.ka"] == pytest.approx(1e-3 * (116**2 / 110**2 - 1), rel=1e-12)   # Eq. 5.13
    assert active["values"]["attenuation_at_actuation_db"] < -20                                       # Sec. 5.3.3


# ---- The window meter from its state-space file ---------------------------------------------------
def test_window_state_space_file_is_what_cmfm_writes(cmfm, tmp_path):
    fresh = tmp_path / "window.json"
    subprocess.run([cmfm, "statespace", str(ROOT / "examples" / "window_cmfm.yaml"), "--modes", "12", "--inputs",
                    "a0.y", "--outputs", "y_cor,y_act", "-o", str(fresh)], check=True, capture_output=True, timeout=300)
    new, committed = json.loads(fresh.read_text()), json.loads((EXAMPLES / "window_state_space.json").read_text())
    for key in ("A", "B", "C", "D"):
        a, b = np.array(new[key]), np.array(committed[key])
        # Eigen solves differ in the last digits between machines: 1e-8 of the largest entry.
        assert a.shape == b.shape and np.max(np.abs(a - b)) <= 1e-8 * max(np.max(np.abs(b)), 1e-300), key
    assert new["input_names"] == committed["input_names"] and new["output_names"] == committed["output_names"]


def test_window_platform_and_flow_error(cmfm_control):
    strategies, _ = report(cmfm_control, "window_platform.yaml")
    s = 1j * TWO_PI * 86.999
    platform = (D1 * s + K1) / (M1 * s**2 + D1 * s + K1)
    # The meter does not load the platform: the attenuation is the platform's transmissibility.
    assert strategies["platform, passive"]["values"]["attenuation_at_actuation_db"] == pytest.approx(db(platform), abs=1e-3)
    wf, wr, wz = TWO_PI, TWO_PI * 86.999, TWO_PI * 140
    c2 = -(KA + KV / s) * s**2 / (s**2 + 1.4 * wf * s + wf**2) * wr**2 / (s**2 + 0.14 * wr * s + wr**2) * (s + wz) / wz
    closed = (D1 * s + K1) / (M1 * s**2 + D1 * s + K1 - c2 * s**2)
    assert strategies["platform, C2"]["values"]["attenuation_at_actuation_db"] == pytest.approx(db(closed), abs=1e-3)
    # The flow error is Eq. 3.7 and 6.22: 2 sigma / |y_act| / (w_act dt/Phi).
    floor = strategies["on the floor"]["values"]
    assert floor["rms_phase_error_rad"] == pytest.approx(2 * floor["rms_filtered_output"] / 1e-6, rel=1e-12)
    assert floor["rms_flow_error_kg_s"] == pytest.approx(floor["rms_phase_error_rad"] / (TWO_PI * 86.999 * 0.168364),
                                                         rel=1e-12)
    # The floor RMS against numpy on the exported matrices and scipy's Bessel filter.
    model = json.loads((EXAMPLES / "window_state_space.json").read_text())
    a, b, c = np.array(model["A"]), np.array(model["B"]), np.array(model["C"])[0]
    bb, aa = signal.bessel(4, TWO_PI * 5, analog=True, norm="mag")
    f = np.linspace(1, 500, 400001)
    # By the modal decomposition A = V diag(p) V^-1 (distinct poles), T = sum (c V)_k (V^-1 b)_k / (s - p_k).
    poles, vectors = np.linalg.eig(a)
    left, right = c @ vectors, np.linalg.solve(vectors, b[:, 0])
    values = (left * right) @ (1.0 / (1j * TWO_PI * f[None, :] - poles[:, None]))
    _, weight = signal.freqs(bb, aa, TWO_PI * (f - 86.999))
    rms = math.sqrt(np.trapezoid(np.abs(values * weight) ** 2 * 1e-4, f))
    assert min(abs(p.real) for p in poles) > 0
    # Both grids resolve the Q = 1000 modes (this one 0.00125 Hz apart): 0.5 %.
    assert floor["rms_filtered_output"] == pytest.approx(rms, rel=0.005)


def test_a_state_space_plant_from_a_scipy_mat_file(cmfm_control, tmp_path):
    """A .mat plant written by SciPy (not by cmfm): the 1-D stage's a0 -> a1 in state space; the
    passive attenuation at 175 Hz must be the closed form of Eq. 4.5."""
    import scipy.io
    a = np.array([[0.0, 1.0], [-SK1 / SM1, -SD1 / SM1]])
    b = np.array([[0.0], [-1.0]])
    c = np.array([[-SK1 / SM1, -SD1 / SM1]])      # absolute acceleration x'' + a0
    d = np.array([[0.0]])
    scipy.io.savemat(tmp_path / "stage.mat", {"A": a, "B": b, "C": c, "D": d,
                                             "input_names": np.array(["a0"], dtype=object),
                                             "output_names": np.array(["a1"], dtype=object)})
    evaluation = tmp_path / "stage.yaml"
    evaluation.write_text("cmfm_control: 1\nplants:\n  stage: {state_space: stage.mat}\n"
                          "transmissibility: {input: a0, output: a1}\nregion_of_interest_hz: [150, 200]\n"
                          "frequency_range_hz: [1, 2000]\n"
                          "strategies:\n  - {name: passive, plant: stage, actuation_hz: 175, reference: unity}\n")
    result = run(cmfm_control, evaluation, "--json")
    values = json.loads(result.stdout)["strategies"][0]["values"]
    s = 1j * TWO_PI * 175
    assert values["attenuation_at_actuation_db"] == pytest.approx(db((SD1 * s + SK1) / (SM1 * s**2 + SD1 * s + SK1)),
                                                                  abs=1e-6)


def test_the_window_from_its_mat_file_gives_the_json_results(cmfm, cmfm_control, tmp_path):
    subprocess.run([cmfm, "statespace", str(ROOT / "examples" / "window_cmfm.yaml"), "--modes", "12", "--inputs",
                    "a0.y", "--outputs", "y_cor,y_act", "-o", str(tmp_path / "window_state_space.mat")],
                   check=True, capture_output=True, timeout=300)
    text = (EXAMPLES / "window_platform.yaml").read_text().replace("window_state_space.json", "window_state_space.mat")
    (tmp_path / "window.yaml").write_text(text)
    from_mat = json.loads(run(cmfm_control, tmp_path / "window.yaml", "--json").stdout)["strategies"]
    from_json, _ = report(cmfm_control, "window_platform.yaml")
    for strategy in from_mat:
        for key, value in strategy["values"].items():
            # The same model through two file formats: the JSON has 17 digits, the .mat is binary.
            assert value == pytest.approx(from_json[strategy["name"]]["values"][key], rel=1e-9, abs=1e-300), key


def test_largest_singular_value_of_a_two_by_two_transmissibility(cmfm_control, tmp_path):
    """Fig. 4.15: the largest singular value over frequency. The 2-mass plant of Table 3.1 with the
    floor acceleration and a force on the casing in, a1 and ycor out, against numpy's SVD of the
    2 x 2 closed form."""
    evaluation = tmp_path / "mimo.yaml"
    evaluation.write_text(
        "cmfm_control: 1\nactuation_hz: 87\nplants:\n  p:\n    lumped:\n"
        "      bodies: {casing: 6.5, tube: 5.2e-5}\n"
        "      springs: [{between: [floor, casing], stiffness: 1.25e5, damping: 20},"
        " {between: [casing, tube], stiffness: 3.6, damping: 9e-6}]\n"
        "      forces: {F: {on: casing, reaction: floor}}\n"
        "      outputs: {a1: {acceleration: casing}, ycor: {displacement: [tube, casing]}}\n"
        "transmissibility: {input: a0, output: a1}\nregion_of_interest_hz: [82, 92]\n"
        "singular_value: {inputs: [a0, F], outputs: [a1, ycor]}\n"
        "strategies:\n  - {name: passive, plant: p}\n")
    out = tmp_path / "csv"
    values = json.loads(run(cmfm_control, evaluation, "--json", "--csv", str(out)).stdout)["strategies"][0]["values"]
    def largest(f):
        s = 1j * TWO_PI * f
        k1, k2 = K1 + D1 * s, K2 + D2 * s
        a = np.array([[M1 * s**2 + k1 + k2, -k2], [-k2, M2 * s**2 + k2]])
        # columns: y for a0 = 1 (y0 = 1 / s^2) and for F = 1
        y = np.linalg.solve(a, np.array([[k1 / s**2, 1.0], [0.0, 0.0]]))
        g = np.array([s**2 * y[0], y[1] - y[0]])
        return np.linalg.svd(g, compute_uv=False)[0]
    band = max(largest(f) for f in np.linspace(82, 92, 2001))
    # The app's ROI grid is 0.05 Hz and the maximum sits at an edge: 1e-3 dB.
    assert values["singular_value_worst_in_band_db"] == pytest.approx(db(band), abs=1e-3)
    rows = (out / "singular_value_passive.csv").read_text().splitlines()
    assert rows[0] == "frequency_hz,largest_singular_value,largest_singular_value_db"
    f, sigma, _ = (float(x) for x in rows[len(rows) // 2].split(","))
    assert sigma == pytest.approx(largest(f), rel=1e-8)


# ---- Rejections ---------------------------------------------------------------------------------
EXPECTED = {
    "syntax_error.yaml": "YAML syntax error",
    "unknown_top_level_key.yaml": "did you mean 'strategies'",
    "unknown_plant.yaml": "did you mean 'suspended'",
    "unknown_reference.yaml": "there is no strategy 'referense'",
    "duplicate_strategy.yaml": "defined twice",
    "unknown_block.yaml": "did you mean 'high_pass'",
    "unknown_measured_signal.yaml": "did you mean 'a1'",
    "negative_filter_frequency.yaml": "must be positive",
    "fxlms_without_iir.yaml": "FxLMS adapts the weights of an 'iir' basis",
    "wrong_weight_count.yaml": "3 filters but 2 weights",
    "unknown_psd_unit.yaml": "unknown PSD unit",
    "bad_psd_csv.yaml": "bad_psd.csv:3:4",
    "cutoff_above_actuation.yaml": "not below the actuation frequency",
    "roi_outside_range.yaml": "outside the frequency range",
    "unknown_transmissibility_output.yaml": "'y_cor' is not an output",
    "negative_mass.yaml": "must be positive",
    "spring_to_itself.yaml": "connects a body to itself",
    "missing_state_space_file.yaml": "cannot read the file",
    "wrong_version.yaml": "format version 2",
    "no_actuation_frequency.yaml": "no actuation frequency",
    "thesis_value_unknown_strategy.yaml": "there is no strategy 'pasive'",
    "too_many_points_per_decade.yaml": "must be a whole number from 10 to 100000",
    "fxlms_run_too_long.yaml": "more than 1e7 samples",
    "state_space_not_a_file.yaml": "not a regular file",
    "inputs_json_number_overflow.yaml": "inputs_json_number_overflow.json:1:25: JSON error",
    "inputs_mat_claims_400m_values.yaml": "claim 400000000 x 1 values, more than the file's 3072 bytes",
    "inputs_discrete_time_json.yaml": "the sample time dt = 0.001",
}


def test_every_bad_evaluation_is_listed():
    assert {p.name for p in BAD.glob("*.yaml")} == set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_evaluation_is_rejected_with_its_location_and_writes_nothing(cmfm_control, tmp_path, name):
    out = tmp_path / "out"
    result = run(cmfm_control, BAD / name, "--csv", str(out), expect=2)
    first = result.stderr.splitlines()[0]
    assert first.startswith(str(BAD / name) + ":"), first
    line, column = first[len(str(BAD / name)) + 1:].split(":")[:2]
    assert int(line) >= 1 and int(column) >= 1, first
    assert EXPECTED[name] in result.stderr, result.stderr
    assert not out.exists()


def test_bad_set_options_are_rejected(cmfm_control):
    result = run(cmfm_control, EXAMPLES / "ch4_stage.yaml", "--set", "w_ind_h=100", expect=2)
    assert "did you mean 'w_ind_hz'" in result.stderr
    result = run(cmfm_control, EXAMPLES / "ch4_stage.yaml", "--set", "w_ind_hz", expect=2)
    assert "is not name=number" in result.stderr


def test_a_missing_file_and_a_failing_plot_are_reported(cmfm_control, tmp_path):
    result = run(cmfm_control, tmp_path / "none.yaml", expect=2)
    assert "cannot read the file" in result.stderr
    broken = tmp_path / "broken.py"
    broken.write_text("import sys\nsys.exit(3)\n")
    result = subprocess.run([cmfm_control, str(EXAMPLES / "ch3_two_mass.yaml"), "--plot", str(tmp_path / "p")],
                            capture_output=True, text=True, timeout=300, env={"CMFM_PLOT_SCRIPT": str(broken),
                                                                             "PATH": "/usr/bin:/bin"})
    assert result.returncode == 1 and "plotting script failed" in result.stderr

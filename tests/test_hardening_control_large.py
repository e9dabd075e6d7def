"""cmfm-control on large plants (issue 13, section 3: a 600-state plant took minutes, because every
frequency of the refined grid cost a cubic or quadratic solve). The evaluation now decomposes each
strategy's system once and sums its modes per frequency, falling back to the refined Hessenberg
solve where the modal sum is not trusted (deep in a stop band, far above the last mode). These
tests check the written transmissibility of 600-state spring-mass chains against an independent
solve of the chain's own tridiagonal dynamic stiffness (LAPACK's banded LU with partial pivoting,
which keeps the relative accuracy of each entry for a tridiagonal matrix), at every grid point.
"""
import csv
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

MASS = 1e-2  # kg per mass
STIFFNESS = 1e4  # N/m per spring
DAMPING_PER_STIFFNESS = 5e-6  # s: stiffness-proportional damping C = 5e-6 K


def chain(masses, grounded):
    """M, C, K of a chain of `masses` equal masses; mass 0 hangs on the casing by one spring, and
    with `grounded` every mass has a spring to the casing (a band-pass chain whose response below
    and above its band falls to 1e-100 over 300 masses)."""
    stiffness = np.zeros((masses, masses))
    for i in range(masses):
        if grounded or i == 0:
            stiffness[i, i] += STIFFNESS
        if i + 1 < masses:
            stiffness[i : i + 2, i : i + 2] += STIFFNESS * np.array([[1, -1], [-1, 1]])
    return MASS * np.eye(masses), DAMPING_PER_STIFFNESS * stiffness, stiffness


def write_plant(path, masses, grounded):
    """The chain as a state space x = [q; q'], input the casing displacement a0 (a force k a0 on
    mass 0), output the displacement of the last mass."""
    mass, damping, stiffness = chain(masses, grounded)
    n = 2 * masses
    a = np.zeros((n, n))
    a[:masses, masses:] = np.eye(masses)
    a[masses:, :masses] = -stiffness / MASS
    a[masses:, masses:] = -damping / MASS
    b = np.zeros((n, 1))
    b[masses, 0] = STIFFNESS / MASS
    c = np.zeros((1, n))
    c[0, masses - 1] = 1.0
    path.write_text(
        json.dumps(
            {
                "A": a.tolist(),
                "B": b.tolist(),
                "C": c.tolist(),
                "D": [[0.0]],
                "input_names": ["a0"],
                "input_units": ["m"],
                "output_names": ["y"],
                "output_units": ["m"],
                "state_names": [f"x{i}" for i in range(n)],
            }
        )
    )


def exact_transmissibility(masses, grounded, frequencies_hz):
    """x_last / a0 from (K + i w C - w^2 M) q = k a0 e_0, one banded solve per frequency."""
    mass, damping, stiffness = chain(masses, grounded)
    out = []
    for f in frequencies_hz:
        w = 2 * np.pi * f
        dynamic = stiffness + 1j * w * damping - w * w * mass
        banded = np.zeros((3, masses), dtype=complex)
        banded[0, 1:] = np.diag(dynamic, 1)
        banded[1, :] = np.diag(dynamic)
        banded[2, :-1] = np.diag(dynamic, -1)
        force = np.zeros(masses, dtype=complex)
        force[0] = STIFFNESS
        out.append(scipy.linalg.solve_banded((1, 1), banded, force)[-1])
    return np.array(out)


def read_csv(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    frequencies = np.array([float(row["frequency_hz"]) for row in rows])
    values = np.array([complex(float(row["real"]), float(row["imag"])) for row in rows])
    return frequencies, values


def evaluate_chain(cmfm_control, tmp_path, masses, grounded):
    """The chain's transmissibility a0 -> y on cmfm-control's grid, from its CSV output."""
    write_plant(tmp_path / "chain.json", masses, grounded)
    (tmp_path / "evaluation.yaml").write_text(
        "cmfm_control: 1\n"
        "plants:\n  chain: {state_space: chain.json}\n"
        "transmissibility: {input: a0, output: y}\n"
        "region_of_interest_hz: [82, 92]\n"
        "frequency_range_hz: [1, 1000]\n"
        "actuation_hz: 87\n"
        "strategies:\n  - {name: chain, plant: chain}\n"
    )
    result = subprocess.run(
        [cmfm_control, str(tmp_path / "evaluation.yaml"), "--csv", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr + result.stdout
    return read_csv(tmp_path / "out" / "transmissibility_chain.csv")


@pytest.mark.parametrize(
    "grounded, resolved",
    # The free chain's response falls to 1e-300 of its peak far above its last mode (318 Hz), the
    # grounded chain's below and above its band (159 ... 318 Hz): below some level of the peak no
    # double-precision solve resolves it (the banded solve underflows to 0 above 600 Hz). Checked
    # relative to each value down to 1e-12 and 1e-6 of the peak, where the values are still
    # resolved (measured: 3e-6 and 2e-6 relative there, against 0.4 at 1e-12 of the grounded
    # chain's peak); below that the error is checked against the peak.
    [(False, 1e-12), (True, 1e-6)],
    ids=["free chain", "grounded chain"],
)
def test_a_600_state_chain_matches_its_own_dynamic_stiffness(cmfm_control, tmp_path, grounded, resolved):
    masses = 300
    frequencies, values = evaluate_chain(cmfm_control, tmp_path, masses, grounded)
    # The grid resolves the 300 resonances (400 points across each).
    assert len(frequencies) > 300 * 100
    # Every 37th point (3300 banded solves) and every point of the region of interest.
    roi = (frequencies >= 82) & (frequencies <= 92)
    sample = np.zeros(len(frequencies), dtype=bool)
    sample[::37] = True
    sample |= roi
    frequencies, values, roi = frequencies[sample], values[sample], roi[sample]
    exact = exact_transmissibility(masses, grounded, frequencies)
    peak = np.abs(exact).max()
    error = np.abs(values - exact)
    # 1e-5: the CSV's 10 significant digits are far finer; the modal sum is trusted to 1e-6 of its
    # value by a worst-case bound, and a resonance with Q ~ 1e3 loses some Q eps in any solve.
    # What this catches is a sum whose terms cancel to round-off (the plain modal sum was wrong by
    # 1e100 relative in the grounded chain's stop band).
    checked = np.abs(exact) >= resolved * peak
    relative = np.where(checked, error / np.maximum(np.abs(exact), 1e-300), 0.0)
    worst = int(np.argmax(relative))
    assert relative[worst] < 1e-5, f"{frequencies[worst]} Hz: {values[worst]} against {exact[worst]}"
    # Everywhere: within 1e-5 of the peak (measured 1.3e-6 for the free chain, at a resonance).
    worst = int(np.argmax(error))
    assert error[worst] < 1e-5 * peak, f"{frequencies[worst]} Hz: {values[worst]} against {exact[worst]}"
    if not grounded:
        # The region of interest (82 ... 92 Hz, 2e-3 of the peak) to full precision: the
        # attenuation and RMS are ratios of these values (measured 5e-8).
        assert (error[roi] / np.abs(exact[roi])).max() < 1e-6

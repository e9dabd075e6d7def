"""A large state-space plant for cmfm-control, and the time cmfm-control takes on it.

The plant: n/2 lightly damped modes (1 to 2000 Hz, damping ratio 0.02) of a structure on a moving
floor, with the floor acceleration a0 and a force Fa as inputs and the displacement y and the
velocity v at the force's point as outputs; its states are mixed by a random orthogonal matrix, so
that A is dense (as an exported FE model's is) and nothing can exploit a block structure. The
evaluation has a passive strategy and one with a collocated velocity feedback (a damper, c = 5 N
s/m: stable for every n), so that the loop's margins and the closed loop are computed too.

    .venv/bin/python bench/large_control_plant.py build/apps/cmfm-control 200 600 1000
"""
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ACTUATION_HZ = 175.0
DAMPER_N_S_PER_M = 5.0


def plant_matrices(states, seed=1):
    """A, B, C, D of the plant with `states` states (even): inputs [a0, Fa], outputs [y, v]."""
    modes = states // 2
    rng = np.random.default_rng(seed)
    omega = 2 * math.pi * np.geomspace(1.0, 2000.0, modes)
    zeta = 0.02
    shape = rng.uniform(0.5, 1.5, modes)          # mode shape at the force's point (unit modal mass)
    participation = rng.uniform(0.1, 1.0, modes)  # floor-acceleration participation
    a = np.zeros((states, states))
    b = np.zeros((states, 2))
    c = np.zeros((2, states))
    for i in range(modes):
        q, dq = 2 * i, 2 * i + 1                   # q_i'' + 2 zeta w q_i' + w^2 q_i = -G_i a0 + phi_i Fa
        a[q, dq] = 1.0
        a[dq, q] = -omega[i] ** 2
        a[dq, dq] = -2 * zeta * omega[i]
        b[dq] = [-participation[i], shape[i]]
        c[0, q] = shape[i]                         # y = sum phi_i q_i (relative to the floor)
        c[1, dq] = shape[i]                        # v = sum phi_i q_i'
    mixing, _ = np.linalg.qr(rng.standard_normal((states, states)))
    return mixing.T @ a @ mixing, mixing.T @ b, c @ mixing, np.zeros((2, 2))


def write_case(folder, states):
    """The plant's JSON and an evaluation of it in `folder`; returns the evaluation's path."""
    a, b, c, d = plant_matrices(states)
    plant = {"A": a.tolist(), "B": b.tolist(), "C": c.tolist(), "D": d.tolist(),
             "input_names": ["a0", "Fa"], "output_names": ["y", "v"]}
    (folder / f"plant_{states}.json").write_text(json.dumps(plant))
    evaluation = folder / f"plant_{states}.yaml"
    evaluation.write_text(
        "cmfm_control: 1\n"
        f"plants:\n  structure: {{state_space: plant_{states}.json}}\n"
        "transmissibility: {input: a0, output: y}\nregion_of_interest_hz: [150, 200]\n"
        "frequency_range_hz: [0.5, 5000]\n"
        "strategies:\n"
        f"  - {{name: passive, plant: structure, actuation_hz: {ACTUATION_HZ:g}, reference: unity}}\n"
        f"  - name: damped\n    plant: structure\n    actuation_hz: {ACTUATION_HZ:g}\n    reference: passive\n"
        "    feedback:\n      - label: damper\n        measure: v\n        actuate: Fa\n"
        f"        controller: [{{gain: {-DAMPER_N_S_PER_M:g}}}]\n")
    return evaluation


def main():
    cmfm_control, sizes = sys.argv[1], [int(n) for n in sys.argv[2:]]
    folder = Path("build-bench-control")
    folder.mkdir(exist_ok=True)
    for states in sizes:
        evaluation = write_case(folder, states)
        # CPU time of the child as well as wall time: on a shared machine the wall time is the
        # load's as much as the program's.
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        result = subprocess.run([cmfm_control, str(evaluation), "--json"], capture_output=True, text=True)
        seconds = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        strategies = json.loads(result.stdout)["strategies"] if result.returncode == 0 else []
        stability = ", ".join(f"{s['name']} {s['stability']}" for s in strategies)
        print(f"{states} states: {cpu:.2f} s CPU, {seconds:.2f} s wall, peak RSS {after.ru_maxrss / 1024:.0f} MiB, "
              f"exit {result.returncode} ({stability})", flush=True)


if __name__ == "__main__":
    main()

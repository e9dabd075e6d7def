"""The 2 x 6 frequency response of a state space written by state_space_bench, with python-control
and with SciPy, timed on the same 1e4 frequencies, and checked against cmfm's first and last values.

    python3 bench/compare_frf.py model.mat
"""
import sys
import time

import numpy as np
import scipy.io
import scipy.linalg

path = sys.argv[1]
m = scipy.io.loadmat(path)
a, b, c, d = m["A"], m["B"], m["C"], m["D"]
sample = scipy.io.loadmat(path + ".sample.mat")["sample"]
frequencies = 1.0 + 1999.0 * np.arange(10000) / 9999.0
omega = 2 * np.pi * frequencies
results = {}

try:
    import control
    system = control.ss(a, b, c, d)
    start = time.perf_counter()
    response = system.frequency_response(omega)
    results["python-control %s frequency_response" % control.__version__] = (time.perf_counter() - start,
                                                                            np.asarray(response.frdata))
except ImportError:
    pass

# SciPy: balance (gebal), then one complex LU per frequency.
start = time.perf_counter()
balanced, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
bb, cb = b / scale[:, None], c * scale[None, :]
eye = np.eye(a.shape[0])
g = np.empty((c.shape[0], b.shape[1], omega.size), complex)
for k, w in enumerate(omega):
    g[:, :, k] = cb @ scipy.linalg.solve(1j * w * eye - balanced, bb) + d
results["scipy.linalg.solve per frequency (balanced)"] = (time.perf_counter() - start, g)

for name, (seconds, g) in results.items():
    ours = np.array([[sample[0, 0] + 1j * sample[0, 1], sample[0, 2] + 1j * sample[0, 3]],
                     [sample[1, 0] + 1j * sample[1, 1], sample[1, 2] + 1j * sample[1, 3]]])
    theirs = np.array([[g[0, 2, 0], g[0, 2, -1]], [g[1, 3, 0], g[1, 3, -1]]])
    print(f"{name}: {seconds * 1e3:.1f} ms, max relative difference to cmfm at the sampled points "
          f"{np.max(np.abs(theirs / ours - 1)):.1e}")

"""cmfm-control's input files, hostile and huge: the evaluation YAML, the state-space .json and .mat
plant files and the PSD CSV must end at once with exit status 2 and a message that names the file
(and a line:column where the file has lines) when they are FIFOs, too large, or claim more than they
hold; SciPy-written (also compressed) and big-endian .mat files and a 300-state plant are read and
evaluated correctly (checked against closed forms and numpy). Every run has a timeout: a hang fails
the test instead of blocking it.
"""
import json
import math
import os
import struct
import subprocess
import zlib
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.sparse

BAD = Path(__file__).resolve().parent / "bad_evaluations"
TWO_PI = 2 * math.pi
# The 1-D stage of Ch. 4 (a mass on a spring and a damper), a0 -> a1: small, with a closed form.
MASS, DAMPING, STIFFNESS = 0.2, 0.75, 7100.0
STAGE_A = [[0.0, 1.0], [-STIFFNESS / MASS, -DAMPING / MASS]]
STAGE_B = [[0.0], [-1.0]]
STAGE_C = [[-STIFFNESS / MASS, -DAMPING / MASS]]   # absolute acceleration x'' + a0
STAGE_D = [[0.0]]


def run(cmfm_control, path, *extra, expect=0, timeout=20):
    # errors="replace": a message may quote a file's bytes that are not UTF-8.
    result = subprocess.run([cmfm_control, str(path), *extra], capture_output=True, text=True, errors="replace",
                            timeout=timeout)
    assert result.returncode == expect, result.stderr + result.stdout
    return result


def evaluation(tmp_path, plant_file, psd_file=None):
    """An evaluation of the stage from `plant_file`; with `psd_file`, an error spectrum from it."""
    text = ("cmfm_control: 1\nplants:\n  stage: {state_space: " + str(plant_file) + "}\n"
            "transmissibility: {input: a0, output: a1}\nregion_of_interest_hz: [150, 200]\n"
            "frequency_range_hz: [1, 2000]\n"
            "strategies:\n  - {name: passive, plant: stage, actuation_hz: 175, reference: unity}\n")
    if psd_file:
        text += "error:\n  spectrum: {csv: " + str(psd_file) + "}\n  demodulation: {cutoff_hz: 10}\n"
    path = tmp_path / "stage.yaml"
    path.write_text(text)
    return path


def closed_form_attenuation_db():
    """|T(j w)| of the stage at 175 Hz in dB: (d s + k) / (m s^2 + d s + k) (Eq. 4.5)."""
    s = 1j * TWO_PI * 175
    return 20 * math.log10(abs((DAMPING * s + STIFFNESS) / (MASS * s**2 + DAMPING * s + STIFFNESS)))


def stage_json(**extra):
    document = {"A": STAGE_A, "B": STAGE_B, "C": STAGE_C, "D": STAGE_D,
                "input_names": ["a0"], "output_names": ["a1"], **extra}
    return json.dumps(document, indent=1)


def stage_mat_variables():
    return {"A": np.array(STAGE_A), "B": np.array(STAGE_B), "C": np.array(STAGE_C), "D": np.array(STAGE_D),
            "input_names": np.array(["a0"], dtype=object), "output_names": np.array(["a1"], dtype=object)}


def first_line(result):
    return result.stderr.splitlines()[0]


# ---- FIFOs: refused at once, never opened for a blocking read ---------------------------------

def test_a_fifo_as_the_evaluation_file_is_refused_at_once(cmfm_control, tmp_path):
    fifo = tmp_path / "evaluation.yaml"
    os.mkfifo(fifo)
    result = run(cmfm_control, fifo, expect=2, timeout=10)
    assert first_line(result).startswith(f"{fifo}:1:1: error:") and "FIFO" in result.stderr


@pytest.mark.parametrize("name", ["plant.json", "plant.mat"])
def test_a_fifo_as_the_state_space_file_is_refused_at_once(cmfm_control, tmp_path, name):
    os.mkfifo(tmp_path / name)
    path = evaluation(tmp_path, name)
    result = run(cmfm_control, path, expect=2, timeout=10)
    # The position is the state_space value in the evaluation file (line 3, column 24).
    assert first_line(result).startswith(f"{path}:3:24: error:"), result.stderr
    assert "FIFO" in result.stderr


def test_a_fifo_as_the_psd_file_is_refused_at_once(cmfm_control, tmp_path):
    (tmp_path / "plant.json").write_text(stage_json())
    os.mkfifo(tmp_path / "floor.csv")
    path = evaluation(tmp_path, "plant.json", tmp_path / "floor.csv")
    result = run(cmfm_control, path, expect=2, timeout=10)
    assert first_line(result).startswith(f"{path}:10:19: error:"), result.stderr
    assert "FIFO" in result.stderr


# ---- files over the documented 64 MiB: refused from their size, not read ----------------------

@pytest.mark.parametrize("name", ["plant.json", "plant.mat", "floor.csv"])
def test_files_over_64_mib_are_refused_from_their_size(cmfm_control, tmp_path, name):
    big = tmp_path / name
    with open(big, "wb") as out:      # sparse: 64 MiB + 1 byte claimed, nothing written
        out.truncate((64 << 20) + 1)
    if name == "floor.csv":
        (tmp_path / "plant.json").write_text(stage_json())
        path = evaluation(tmp_path, "plant.json", big)
    else:
        path = evaluation(tmp_path, name)
    result = run(cmfm_control, path, expect=2, timeout=10)
    assert str(67108865) in result.stderr and "more than the limit of 67108864 bytes" in result.stderr


# ---- JSON state spaces ------------------------------------------------------------------------

@pytest.mark.parametrize("text, where, message", [
    # 1e400 overflows a double: nlohmann throws out_of_range (no position) unless asked by SAX.
    ('{"A": [[0, 1e400]]}', "1:12", "number overflow parsing '1e400'"),
    ('{\n "A": [[NaN]]}', "2:9", "syntax error"),
    ('{\n "A": [[1, -Infinity]]}', "2:13", "syntax error"),
    ('{"A": [], "input_names": ["a\xff"]}', "1:29", "ill-formed UTF-8 byte; last read: '\"a\\xFF'"),
    ('[' * 100000, "1:100001", "syntax error"),          # deep nesting: no stack overflow, no hang
])
def test_json_that_is_not_a_state_space_is_refused_with_its_position(cmfm_control, tmp_path, text, where, message):
    (tmp_path / "plant.json").write_bytes(text.encode("latin-1"))
    result = run(cmfm_control, evaluation(tmp_path, "plant.json"), expect=2)
    # The loader's message names the YAML entry and then the JSON file's own position.
    assert f"{tmp_path / 'plant.json'}:{where}: JSON error" in result.stderr, result.stderr
    assert message in result.stderr


def test_a_json_state_space_whose_matrices_do_not_fit_the_names_is_refused(cmfm_control, tmp_path):
    (tmp_path / "plant.json").write_text(stage_json(input_names=["a0", "extra"]))
    result = run(cmfm_control, evaluation(tmp_path, "plant.json"), expect=2)
    # At the key of the list or matrix whose size does not fit (test_hardening_state_space_sizes.py).
    assert "2 input names for the 1 columns of B" in result.stderr
    (tmp_path / "plant.json").write_text(stage_json(B=[[0.0], [-1.0], [2.0]]))
    result = run(cmfm_control, evaluation(tmp_path, "plant.json"), expect=2)
    assert "B is 3 x 1 but A has 2 states" in result.stderr


def test_a_json_state_space_with_a_bad_entry_names_its_key_position(cmfm_control, tmp_path):
    (tmp_path / "plant.json").write_text(stage_json(C=[[1.0, "x"]]))
    result = run(cmfm_control, evaluation(tmp_path, "plant.json"), expect=2)
    # indent=1: "A" on line 2, "B" ... on the following lines; "C" is the key on line 15.
    line = stage_json(C=[[1.0, "x"]]).splitlines().index(' "C": [') + 1
    assert f"plant.json:{line}:2: the matrix 'C' has an entry that is not a number (row 1, column 2)" in result.stderr


# ---- .mat files: every size checked against the bytes there -----------------------------------

def mat_header(order="<"):
    """The 128-byte v5 header; `order` ">" for a big-endian writer (version and mark swapped)."""
    text = b"MATLAB 5.0 MAT-file, crafted by tests/test_hardening_control_inputs.py"
    return text.ljust(116, b" ") + bytes(8) + struct.pack(f"{order}H", 0x0100) + struct.pack(f"{order}H", 0x4D49)


def element(data_type, data, order="<"):
    return struct.pack(f"{order}II", data_type, len(data)) + data + bytes(-len(data) % 8)


def array_element(name, array_class, dims, data_type, payload, order="<"):
    content = (element(6, struct.pack(f"{order}II", array_class, 0), order)
               + element(5, struct.pack(f"{order}{len(dims)}i", *dims), order)
               + element(1, name.encode(), order) + element(data_type, payload, order))
    return struct.pack(f"{order}II", 14, len(content)) + content


def matrix_element(name, rows, cols, values, data_type=9, value_format="d", order="<"):
    """A miMATRIX of class double whose dimensions say rows x cols and whose data holds `values`."""
    return array_element(name, 6, (rows, cols), data_type,
                         struct.pack(f"{order}{len(values)}{value_format}", *values), order)


def test_a_big_endian_mat_plant_gives_the_closed_form(cmfm_control, tmp_path):
    # MATLAB on a big-endian machine: "MI" at byte 126, every tag and value big-endian; the names
    # as 1 x 2 char arrays of 16-bit code units (MATLAB's own char type).
    body = mat_header(">")
    for name, matrix in (("A", STAGE_A), ("B", STAGE_B), ("C", STAGE_C), ("D", STAGE_D)):
        values = [v for column in zip(*matrix) for v in column]     # column-major, as MATLAB stores it
        body += matrix_element(name, len(matrix), len(matrix[0]), values, order=">")
    for name, text in (("input_names", "a0"), ("output_names", "a1")):
        body += array_element(name, 4, (1, 2), 4, struct.pack(">2H", *map(ord, text)), ">")
    assert body[126:128] == b"MI"
    (tmp_path / "plant.mat").write_bytes(body)
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), "--json")
    values = json.loads(result.stdout)["strategies"][0]["values"]
    assert values["attenuation_at_actuation_db"] == pytest.approx(closed_form_attenuation_db(), abs=1e-6)


def test_a_mat_file_whose_header_claims_400_million_values_is_refused_before_allocating(cmfm_control, tmp_path):
    # 3 kB that claims 400 000 000 x 1 doubles (3.2 GB): refused from the bytes, at once.
    values = [0.0] * 360
    (tmp_path / "plant.mat").write_bytes(mat_header() + matrix_element("A", 400_000_000, 1, values))
    assert (tmp_path / "plant.mat").stat().st_size < 3100
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2, timeout=10)
    assert "dimensions claim 400000000 x 1 values, more than the file's 3072 bytes hold" in result.stderr
    assert first_line(result).startswith(f"{tmp_path / 'stage.yaml'}:3:24: error:")


@pytest.mark.parametrize("dims, message", [
    ((2**31 - 1, 2**31 - 1), "claim 2147483647 x 2147483647 values, more than the file's"),   # no overflow
    ((-1, 1), "negative dimension -1"),
    ((4, 1), "dimensions claim 4 values, but its data holds 1"),
])
def test_a_mat_file_with_impossible_dimensions_is_refused(cmfm_control, tmp_path, dims, message):
    (tmp_path / "plant.mat").write_bytes(mat_header() + matrix_element("A", *dims, [1.0]))
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2, timeout=10)
    assert message in result.stderr


def test_a_mat_element_that_claims_more_bytes_than_are_left_is_refused(cmfm_control, tmp_path):
    whole = mat_header() + matrix_element("A", 2, 2, [1.0, 2.0, 3.0, 4.0])
    (tmp_path / "plant.mat").write_bytes(whole[:-9])             # cut inside the data
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2, timeout=10)
    assert "claims" in result.stderr and "are left" in result.stderr
    (tmp_path / "plant.mat").write_bytes(mat_header()[:100])     # cut inside the header
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2, timeout=10)
    assert "too short for a .mat file's 128-byte header" in result.stderr


def test_a_compressed_mat_element_that_inflates_beyond_64_mib_is_refused(cmfm_control, tmp_path):
    # 80 MiB of zeros deflate to some 80 kB: the bound is on what comes out, not on what goes in.
    bomb = zlib.compress(matrix_element("A", 10 << 20, 1, [0.0] * (10 << 20)), 9)
    (tmp_path / "plant.mat").write_bytes(mat_header() + struct.pack("<II", 15, len(bomb)) + bomb)
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2, timeout=10)
    assert "inflates to more than 67108864 bytes" in result.stderr


def test_mat_files_of_other_versions_are_refused_with_how_to_save_them(cmfm_control, tmp_path):
    scipy.io.savemat(tmp_path / "plant.mat", {k: v for k, v in stage_mat_variables().items() if k in "ABCD"},
                     format="4")
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2)
    assert "not a MATLAB v5 .mat file" in result.stderr and "save -v7" in result.stderr
    (tmp_path / "plant.mat").write_bytes(mat_header()[:124] + struct.pack("<H", 0x0200) + b"IM")
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2)
    assert "v7.3 (HDF5)" in result.stderr


@pytest.mark.parametrize("compressed", [False, True])
def test_a_scipy_mat_plant_plain_or_compressed_gives_the_closed_form(cmfm_control, tmp_path, compressed):
    scipy.io.savemat(tmp_path / "plant.mat", stage_mat_variables(), do_compression=compressed)
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), "--json")
    values = json.loads(result.stdout)["strategies"][0]["values"]
    # The same closed form as test_control_cli's SciPy plant; 1e-6 dB is far above double rounding
    # of a 2-state response and far below any modelling difference.
    assert values["attenuation_at_actuation_db"] == pytest.approx(closed_form_attenuation_db(), abs=1e-6)


def test_a_mat_plant_stored_in_small_integer_types_reads_as_its_values(cmfm_control, tmp_path):
    # MATLAB stores a double matrix of small integers as miINT16 etc.; the values are what counts.
    # An identity D = 1 (int8) and B = [0; -1] (int16) beside double A and C.
    variables = stage_mat_variables()
    scipy.io.savemat(tmp_path / "doubles.mat", {k: v for k, v in variables.items() if k not in ("B",)})
    body = (tmp_path / "doubles.mat").read_bytes()
    (tmp_path / "plant.mat").write_bytes(body + matrix_element("B", 2, 1, [0, -1], data_type=3, value_format="h"))
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), "--json")
    values = json.loads(result.stdout)["strategies"][0]["values"]
    assert values["attenuation_at_actuation_db"] == pytest.approx(closed_form_attenuation_db(), abs=1e-6)


# ---- discrete-time plants: refused, with how to convert ---------------------------------------

def test_a_discrete_time_mat_plant_from_python_control_is_refused(cmfm_control, tmp_path):
    import control
    continuous = control.ss(np.array(STAGE_A), np.array(STAGE_B), np.array(STAGE_C), np.array(STAGE_D))
    discrete = control.c2d(continuous, 1e-4)
    variables = {"A": discrete.A, "B": discrete.B, "C": discrete.C, "D": discrete.D, "dt": discrete.dt,
                 "input_names": np.array(["a0"], dtype=object), "output_names": np.array(["a1"], dtype=object)}
    scipy.io.savemat(tmp_path / "plant.mat", variables)
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2)
    assert "sample time dt = 0.0001" in result.stderr and "discrete-time" in result.stderr
    assert "d2c" in result.stderr
    # A sample time stored as a kind the reader skips (a cell, a struct, sparse, complex) is refused
    # too, never read as a continuous plant.
    for other in (np.array([1e-4], dtype=object), {"v": 1e-4}, scipy.sparse.csc_matrix([[1e-4]]), 1e-4j):
        scipy.io.savemat(tmp_path / "plant.mat", {**variables, "dt": other})
        result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2)
        assert "sample time 'dt' that is not a real number" in result.stderr, result.stderr
    # A complex A is named as such, not called missing.
    scipy.io.savemat(tmp_path / "plant.mat", {**variables, "dt": 0.0, "A": discrete.A * (1 + 1j)})
    result = run(cmfm_control, evaluation(tmp_path, "plant.mat"), expect=2)
    assert "'A' in the .mat file is not a real matrix" in result.stderr, result.stderr
    # dt = 0 is python-control's continuous time: read as before.
    variables.update({"A": continuous.A, "B": continuous.B, "C": continuous.C, "D": continuous.D, "dt": 0.0})
    scipy.io.savemat(tmp_path / "plant.mat", variables)
    run(cmfm_control, evaluation(tmp_path, "plant.mat"))


def test_a_discrete_time_json_plant_is_refused_at_its_sample_time(cmfm_control, tmp_path):
    text = stage_json(Ts=0.001)
    (tmp_path / "plant.json").write_text(text)
    result = run(cmfm_control, evaluation(tmp_path, "plant.json"), expect=2)
    line = text.splitlines().index(' "Ts": 0.001') + 1
    assert f"plant.json:{line}:2: the state space has the sample time Ts = 0.001" in result.stderr


# ---- the corpus files of this topic -----------------------------------------------------------

def test_the_inputs_corpus_files_are_refused_within_the_time(cmfm_control):
    names = sorted(p.name for p in BAD.glob("inputs_*.yaml"))
    assert len(names) >= 3
    for name in names:
        result = run(cmfm_control, BAD / name, expect=2, timeout=20)
        assert first_line(result).startswith(f"{BAD / name}:"), result.stderr


# ---- a large plant: evaluated in O(n) per frequency, and right -------------------------------

def test_a_300_state_plant_gives_numpy_s_transmissibility_open_and_closed(cmfm_control, tmp_path):
    """bench/large_control_plant.py's dense plant (BENCHMARKS.md times it at 200 to 1000 states;
    300 here keeps the test fast under the sanitizers) against numpy's direct solve of
    C (j w I - A)^-1 B at the actuation frequency, open and with the damper u_Fa = -c v closed."""
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
    from large_control_plant import ACTUATION_HZ, DAMPER_N_S_PER_M, plant_matrices, write_case
    states = 300
    result = run(cmfm_control, write_case(tmp_path, states), "--json", timeout=120)   # a hang guard only
    values = {s["name"]: s["values"] for s in json.loads(result.stdout)["strategies"]}
    a, b, c, _ = plant_matrices(states)
    s = 1j * TWO_PI * ACTUATION_HZ
    open_loop = c[0] @ np.linalg.solve(s * np.eye(states) - a, b[:, 0])
    closed_a = a - DAMPER_N_S_PER_M * np.outer(b[:, 1], c[1])
    closed_loop = c[0] @ np.linalg.solve(s * np.eye(states) - closed_a, b[:, 0])
    # 1e-6 dB is a relative 1.2e-7 in magnitude: far above the modal sum's rounding (kappa(V) eps
    # with kappa(V) ~ 1 for this normal-like A) and far below any wrong term (each mode is 1e-3 or
    # more of the sum at 175 Hz).
    assert values["passive"]["attenuation_at_actuation_db"] == pytest.approx(
        20 * math.log10(abs(open_loop)), abs=1e-6)
    assert values["damped"]["attenuation_at_actuation_db"] == pytest.approx(
        20 * math.log10(abs(closed_loop) / abs(open_loop)), abs=1e-6)


# ---- mutated .mat and JSON files: read or refused, never a crash or a hang ---------------------

@pytest.mark.parametrize("compressed", [False, True])
def test_mutated_state_space_files_end_with_exit_0_1_or_2(cmfm_control, tmp_path, compressed):
    """A small mutation fuzzer with a fixed seed (the libFuzzer targets go further, see
    scripts/test.sh): bytes of a SciPy .mat and of the JSON overwritten at random; each run must end
    with 0, 1 or 2 (a signal is a negative return code) and within the timeout."""
    scipy.io.savemat(tmp_path / "good.mat", stage_mat_variables(), do_compression=compressed)
    sources = {"plant.mat": (tmp_path / "good.mat").read_bytes(), "plant.json": stage_json().encode()}
    rng = np.random.default_rng(13)
    for name, good in sources.items():
        path = evaluation(tmp_path, name)
        for _ in range(12):
            mutant = bytearray(good)
            for at in rng.integers(0, len(mutant), size=int(rng.integers(1, 8))):
                mutant[at] = int(rng.integers(0, 256))
            (tmp_path / name).write_bytes(bytes(mutant))
            result = subprocess.run([cmfm_control, str(path)], capture_output=True, timeout=20)
            assert result.returncode in (0, 1, 2), (name, bytes(mutant), result.stderr)

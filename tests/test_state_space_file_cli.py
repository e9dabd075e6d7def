"""The state-space file of `cmfm statespace` (docs/state-space-file.md): the .json and the .mat of one
model hold the same keys and the same values, read by SciPy and by the json module (independent
readers); every input, output and state has a unit; and cmfm-control, which reads the file, links no
finite-element library."""
import json
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

from cli_support import run

ROOT = pathlib.Path(__file__).resolve().parents[1]
WINDOW = ROOT / "examples" / "window_cmfm.yaml"


def write_both(cmfm, tmp_path, *extra):
    paths = {}
    for ending in ("json", "mat"):
        paths[ending] = tmp_path / f"window.{ending}"
        status, out, err = run(cmfm, "statespace", WINDOW, "--modes", "6", "--inputs", "M_act,a0.y,coriolis",
                               "--coriolis-mode", "3", "--outputs", "y_act,y_cor,modal", "--flow", "0.01", "-o", paths[ending],
                               *extra)
        assert status == 0, err
    return paths


def mat_value(value):
    """A scipy.io.loadmat value as the JSON file holds it."""
    if value.dtype.kind == "U":
        return str(value[0]) if value.size else ""
    if value.dtype == object:  # a cell of strings
        return [str(item[0]) if item.size else "" for item in value.ravel()]
    return value


def test_json_and_mat_hold_the_same_keys_and_values(cmfm, tmp_path):
    from scipy import io
    paths = write_both(cmfm, tmp_path, "--static-correction")
    document = json.loads(paths["json"].read_text())
    mat = {k: v for k, v in io.loadmat(paths["mat"]).items() if not k.startswith("__")}
    assert set(document) == set(mat)
    for key, value in document.items():
        ours = mat_value(mat[key])
        if isinstance(value, str) or (isinstance(value, list) and value and isinstance(value[0], str)):
            assert ours == value, key
        elif isinstance(value, bool):
            assert ours.shape == (1, 1) and ours[0, 0] == float(value), key
        else:
            # Exact: JSON has 17 significant digits of every double, the .mat the double itself.
            expected = np.array(value, dtype=float)
            if key in ("A", "B", "C", "D") or expected.ndim == 2:
                assert ours.shape == expected.shape, key
            assert np.array_equal(ours.ravel(), expected.ravel()), key
    assert document["format"] == "cmfm state space" and document["format_version"] == 1
    assert document["mass_flow_kg_s"] == 0.01 and document["static_correction"] is True
    assert document["stable"] is True and document["stability_unstable_eigenvalues_rad_s"] == []


def test_every_signal_and_state_has_a_unit(cmfm, tmp_path):
    document = json.loads(write_both(cmfm, tmp_path)["json"].read_text())
    states = len(document["A"])
    assert len(document["state_names"]) == len(document["state_units"]) == states == 12
    assert document["state_units"] == ["kg^0.5 m"] * 6 + ["kg^0.5 m/s"] * 6
    assert dict(zip(document["input_names"], document["input_units"]))["a0.y"] == "m/s^2"
    units = dict(zip(document["output_names"], document["output_units"]))
    assert units["y_act"] == "m" and units["y_cor"] == "m" and units["z1"] == "kg^0.5 m"
    assert all(document["input_units"]) and all(document["output_units"])
    assert len(document["input_units"]) == len(document["B"][0])


def test_standard_output_is_the_same_document(cmfm, tmp_path):
    paths = write_both(cmfm, tmp_path)
    status, out, err = run(cmfm, "statespace", WINDOW, "--modes", "6", "--inputs", "M_act,a0.y,coriolis",
                           "--coriolis-mode", "3", "--outputs", "y_act,y_cor,modal", "--flow", "0.01", "-o", "-")
    assert status == 0, err
    assert json.loads(out) == json.loads(paths["json"].read_text())


def test_cmfm_control_links_no_finite_element_library(cmfm, cmfm_control):
    if shutil.which("ldd") is None:
        pytest.skip("no ldd on this machine")
    control = subprocess.run(["ldd", cmfm_control], capture_output=True, text=True, check=True).stdout
    for library in ("libcholmod", "libklu", "libumfpack", "libspqr", "libamd"):
        assert library not in control, control
    # The FE program links CHOLMOD and KLU, never the GPL UMFPACK.
    fe = subprocess.run(["ldd", cmfm], capture_output=True, text=True, check=True).stdout
    assert "libcholmod" in fe and "libumfpack" not in fe, fe


@pytest.mark.parametrize("mode, message", [
    (None, "error: --inputs coriolis: needs the basis vector whose modal velocity makes the force. give "
           "--coriolis-mode N, N from 1 to"),
    ("40", "error: --coriolis-mode 40: is not a vector of the basis. give --coriolis-mode N, N from 1 to"),
])
def test_a_coriolis_input_without_its_mode_is_a_command_line_error(cmfm, tmp_path, mode, message):
    extra = [] if mode is None else ["--coriolis-mode", mode]
    target = tmp_path / "m.json"
    status, out, err = run(cmfm, "statespace", WINDOW, "--modes", "6", "--inputs", "coriolis", "--outputs", "y_act",
                           *extra, "-o", target)
    assert status == 2 and message in err, err
    assert not target.exists()

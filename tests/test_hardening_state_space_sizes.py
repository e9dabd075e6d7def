"""Sizes in a JSON state-space file that do not fit (issue 13, section 5: every bad input at a real
position; the dimension errors were all at path:1:1). Each is reported at the key of the matrix
or list that has the wrong size."""
import json
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "control"


def drop_last_column(matrix):
    return [row[:-1] for row in matrix]


CASES = {
    "C": (lambda d: d.update(C=drop_last_column(d["C"])), "C is 2 x 23 but A has 24 states"),
    "B": (lambda d: d.update(B=d["B"][:-1]), "B is 23 x 1 but A has 24 states"),
    "A": (lambda d: d.update(A=drop_last_column(d["A"])), "A is 24 x 23, not square"),
    "input_names": (lambda d: d.update(input_names=["a", "b"]), "2 input names for the 1 columns of B"),
    "output_names": (lambda d: d.update(output_names=["y"]), "1 output names for the 2 rows of C"),
    "D": (lambda d: d.update(D=[[0.0, 0.0], [0.0, 0.0]]), "D is 2 x 2 but there are 2 outputs and 1 inputs"),
}


@pytest.mark.parametrize("key", list(CASES))
def test_a_size_that_does_not_fit_is_reported_at_its_key(cmfm_control, tmp_path, key):
    change, message = CASES[key]
    plant = json.loads((EXAMPLES / "window_state_space.json").read_text())
    change(plant)
    text = json.dumps(plant, indent=1)
    (tmp_path / "plant.json").write_text(text)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.startswith(f' "{key}":'))
    evaluation = (EXAMPLES / "window_platform.yaml").read_text().replace("window_state_space.json", "plant.json")
    (tmp_path / "evaluation.yaml").write_text(evaluation)
    result = subprocess.run(
        [cmfm_control, str(tmp_path / "evaluation.yaml")], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2, result.stdout + result.stderr
    assert f"plant.json:{line}:2: {message}" in result.stderr, result.stderr

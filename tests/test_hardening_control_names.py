"""Signal names with a NUL byte in a state-space file (issue 13, section 4: a NUL byte is refused,
never cut): the message named the signal up to the NUL and the evaluation went on."""
import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples" / "control"


def test_a_nul_byte_in_a_signal_name_is_refused(cmfm_control, tmp_path):
    plant = json.loads((EXAMPLES / "window_state_space.json").read_text())
    plant["output_names"][0] = "y_c\u0000or"
    (tmp_path / "plant.json").write_text(json.dumps(plant))
    evaluation = (EXAMPLES / "window_platform.yaml").read_text().replace("window_state_space.json", "plant.json")
    (tmp_path / "evaluation.yaml").write_text(evaluation)
    result = subprocess.run(
        [cmfm_control, str(tmp_path / "evaluation.yaml")], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 2, result.stdout + result.stderr
    assert "plant.json" in result.stderr
    assert "the signal name 'y_c\\0...' contains a NUL byte" in result.stderr

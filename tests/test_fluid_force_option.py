"""The fluid-force model as a user option (issue 14, section 2: the conventional variant was only
AssemblyOptions::fluid_forces): `fluid_forces: combined | conventional` in the model file and
`--fluid-forces` on every command. The conventional theory leaves out the steady axial force of the
fluid load on kinks and bends, and predicts a divergence of clamped curved pipes that does not
exist (Paidoussis, vol. 1, ch. 6; docs/formulation.md); the combined model (the default) does not.
On a straight pipe there is no steady load, so both models are the same."""
import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WINDOW = ROOT / "examples" / "window_cmfm.yaml"
STRAIGHT = ROOT / "examples" / "straight_pipe.yaml"


def run(cmfm, *args):
    return subprocess.run([cmfm, *map(str, args)], capture_output=True, text=True, timeout=300)


def frequencies(cmfm, *args):
    result = run(cmfm, "modes", *args, "--json")
    assert result.returncode == 0, result.stderr
    return [mode["frequency_hz"] for mode in json.loads(result.stdout)["modes"]]


def test_the_conventional_theory_diverges_where_the_combined_model_does_not(cmfm):
    at_rest = frequencies(cmfm, WINDOW, "--count", "2")
    combined = frequencies(cmfm, WINDOW, "--count", "2", "--flow", "1e-3")
    conventional = frequencies(cmfm, WINDOW, "--count", "2", "--flow", "1e-3", "--fluid-forces", "conventional")
    # Combined: 1e-3 kg/s of air barely changes the window's first mode (measured 3e-6 relative).
    assert abs(combined[0] - at_rest[0]) < 1e-4 * at_rest[0]
    # Conventional: the first mode has diverged (printed as a negative frequency, omega^2 < 0).
    assert conventional[0] < 0


def test_the_model_file_key_and_the_option_agree(cmfm, tmp_path):
    text = WINDOW.read_text()
    model = tmp_path / "conventional.yaml"
    model.write_text(text + "\nfluid_forces: conventional\n")
    from_file = frequencies(cmfm, model, "--count", "3", "--flow", "1e-4")
    from_option = frequencies(cmfm, WINDOW, "--count", "3", "--flow", "1e-4", "--fluid-forces", "conventional")
    assert from_file == from_option
    # The option replaces the file's choice.
    assert frequencies(cmfm, model, "--count", "3", "--flow", "1e-4", "--fluid-forces", "combined") == frequencies(
        cmfm, WINDOW, "--count", "3", "--flow", "1e-4"
    )
    check = run(cmfm, "check", model, "--json")
    assert check.returncode == 0, check.stderr
    assert json.loads(check.stdout)["fluid_forces"] == "conventional"
    assert "fluid forces: conventional" in run(cmfm, "check", model).stdout


def test_a_straight_pipe_has_no_steady_load_to_differ_by(cmfm):
    combined = frequencies(cmfm, STRAIGHT, "--count", "4")
    conventional = frequencies(cmfm, STRAIGHT, "--count", "4", "--fluid-forces", "conventional")
    for a, b in zip(combined, conventional):
        assert abs(a - b) <= 1e-9 * abs(a)


def test_an_unknown_fluid_force_model_is_refused_at_its_place(cmfm, tmp_path):
    model = tmp_path / "classic.yaml"
    lines = WINDOW.read_text().splitlines() + ["fluid_forces: classic"]
    model.write_text("\n".join(lines) + "\n")
    result = run(cmfm, "check", model)
    assert result.returncode == 2
    assert f"classic.yaml:{len(lines)}:15: error: fluid_forces 'classic' is not a fluid-force model" in result.stderr
    assert "combined" in result.stderr and "conventional" in result.stderr
    result = run(cmfm, "check", WINDOW, "--fluid-forces", "classic")
    assert result.returncode == 2
    assert result.stderr.startswith("error: --fluid-forces classic: is not a fluid-force model"), result.stderr

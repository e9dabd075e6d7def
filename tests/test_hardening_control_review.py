"""cmfm-control: the cases an independent hostile review found after the first hardening round
(issue 13): counts and orders that are not whole numbers, strategy names that cannot name a file,
empty output folders, a grid or an FxLMS run larger than the documented bounds, parser errors in
the command-line form. Each case is a one-line edit of an example file.

Run:  python -m pytest -q tests/test_hardening_control_review.py --cmfm-control build/apps/cmfm-control
"""
import pathlib
import re

import pytest

from cli_support import run

EXAMPLES = pathlib.Path(__file__).resolve().parent.parent / "examples" / "control"
POSITION = re.compile(r"^[^\n]*\.yaml:(?P<line>\d+):(?P<column>\d+): error: ")


def edited(tmp_path, name, old, new):
    """The example `name` with the text `old` replaced once by `new`, written to tmp_path."""
    text = (EXAMPLES / name).read_text()
    assert old in text, f"{old!r} is not in {name}"
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


def assert_refused(result, expected, line=None):
    status, out, err = result
    assert status == 2, f"exit status {status}; stderr:\n{err}"
    assert out == ""
    assert expected in err, err
    if line is not None:
        match = POSITION.match(err)
        assert match and int(match["line"]) == line, err


CH4_FXLMS = "          duration_s: 20\n"


@pytest.mark.parametrize("value", ["2.5", "0", "1e9", "-3"])
def test_a_band_order_that_is_not_a_whole_number_in_range_is_refused(cmfm_control, tmp_path, value):
    path = edited(tmp_path, "ch4_stage.yaml", CH4_FXLMS, CH4_FXLMS + f"          band_order: {value}\n")
    line = path.read_text().splitlines().index(f"          band_order: {value}") + 1
    assert_refused(run(cmfm_control, path), "band_order is", line)


def test_an_fxlms_run_past_1e7_samples_is_refused_at_its_duration(cmfm_control, tmp_path):
    # 5000 s at the example's 10 kHz: 5e7 samples, which took more than 20 s (and 1e8 5.5 GB).
    path = edited(tmp_path, "ch4_stage.yaml", CH4_FXLMS, "          duration_s: 5000\n")
    line = path.read_text().splitlines().index("          duration_s: 5000") + 1
    assert_refused(run(cmfm_control, path), "more than 1e7 samples", line)


def test_a_grid_of_more_than_1e5_points_is_refused(cmfm_control, tmp_path):
    # 12 decades at 1e5 points per decade: 1.2e6 points, which took a minute on the window plant.
    path = edited(tmp_path, "ch3_two_mass.yaml", "frequency_range_hz: [1, 1000]\n",
                  "frequency_range_hz: [1e-3, 1e9]\npoints_per_decade: 1e5\n")
    assert_refused(run(cmfm_control, path), "the grid would have 1.2e+06 points")


@pytest.mark.parametrize("name", ['""', "x" * 101])
def test_a_strategy_name_that_cannot_name_a_file_is_refused(cmfm_control, tmp_path, name):
    path = edited(tmp_path, "ch3_two_mass.yaml", "{name: passive,", "{name: " + name + ",")
    line = next(i for i, l in enumerate(path.read_text().splitlines(), 1) if l.startswith("  - {name: " + name))
    assert_refused(run(cmfm_control, path), "a strategy name must have 1 to 100 characters", line)


@pytest.mark.parametrize("option", ["--csv", "--plot"])
def test_an_empty_output_folder_is_refused(cmfm_control, option):
    status, out, err = run(cmfm_control, EXAMPLES / "ch3_two_mass.yaml", option, "")
    assert status == 2 and out == ""
    assert err.startswith(f"error: {option} '': is an empty folder name"), err


@pytest.mark.parametrize("args", [["--bogus"], [], ["--set"]])
def test_parser_errors_are_command_line_errors(cmfm_control, args):
    extra = [EXAMPLES / "ch3_two_mass.yaml"] if args else []
    status, out, err = run(cmfm_control, *extra, *args)
    assert status == 2 and out == ""
    assert err.startswith("error: "), err

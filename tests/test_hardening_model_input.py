"""Hardening of the input loaders (issue 13, §4 and §5, model side): no silently wrong answer and
exact messages.

- the model corpus tests/bad_models/input_*.yaml runs in tests/test_cli.py (test_bad_model);
- the flow-continuity warnings tests/bad_models/input_warnings/*.yaml (header '# warning:',
  '# warning-line:', '# warning-column:') and the evaluation-loader cases
  tests/bad_evaluations/input/*.yaml (header '# expect:', '# expect-line:', '# expect-column:')
  run here, with the CLI cases: CR-only line endings, empty files, --set expressions.

Run:  python -m pytest -q tests/test_hardening_model_input.py --cmfm build/apps/cmfm \
          --cmfm-control build/apps/cmfm-control
"""
import json
import pathlib
import re
import subprocess

import pytest

from cli_support import header, run

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
BAD = HERE / "bad_models"
FLOW_WARNINGS = sorted((BAD / "input_warnings").glob("*.yaml"))
BAD_EVALUATIONS = sorted((HERE / "bad_evaluations" / "input").glob("*.yaml"))
EXAMPLE = ROOT / "examples" / "straight_pipe.yaml"
CONTROL_EXAMPLE = ROOT / "examples" / "control" / "ch3_two_mass.yaml"
ERROR_LINE = re.compile(r"^(?P<file>.*\.yaml):(?P<line>\d+):(?P<column>\d+): error: ")


def assert_error_at(status, out, err, path, line, column, expected):
    """Exit status 2, nothing on stdout, 'PATH:LINE:COLUMN: error:' and the expected text first on stderr."""
    assert status == 2, f"exit status {status}, expected 2; stderr:\n{err}"
    assert out == "", out
    first = err.splitlines()[0]
    match = ERROR_LINE.match(first)
    assert match, f"not 'FILE:LINE:COLUMN: error: ...': {first}"
    assert pathlib.Path(match["file"]).name == pathlib.Path(path).name, first
    assert (int(match["line"]), int(match["column"])) == (line, column), first
    assert expected in err, err


def model_text(**changes):
    """The straight-pipe example with lines replaced: {old line: new line}."""
    text = EXAMPLE.read_text()
    for old, new in changes.items():
        assert old in text, old
        text = text.replace(old, new)
    return text


# ---------------------------------------------------------------------------------------------
# Flow continuity at junctions (warnings, errors with --strict)
# ---------------------------------------------------------------------------------------------

def test_flow_warning_corpus_is_there():
    assert len(FLOW_WARNINGS) >= 2


@pytest.mark.parametrize("path", FLOW_WARNINGS, ids=[p.name for p in FLOW_WARNINGS])
def test_flow_continuity_warning(cmfm, path):
    meta = header(path)
    status, out, err = run(cmfm, "check", path)
    assert status == 0 and "valid" in out, err
    warnings = [l for l in err.splitlines() if ": warning: " in l]
    first = next((l for l in warnings if meta["warning"][0] in l), None)
    assert first, f"no warning with {meta['warning'][0]!r}:\n{err}"
    where = first.split(": warning: ")[0]
    assert where.endswith(f"{path.name}:{meta['warning-line'][0]}:{meta['warning-column'][0]}"), first
    status, out, err = run(cmfm, "check", path, "--strict")
    assert status == 2 and out == "" and meta["warning"][0] in err and "--strict" in err, err


PARALLEL = (BAD / "input_warnings" / "flow_two_parallel_tubes_at_one.yaml").read_text()


def parallel_tubes(upper, lower):
    """The two parallel tubes of the warning case with the flow fractions given (as YAML text)."""
    text = PARALLEL.replace("    ends: {inlet: inlet, outlet: outlet}\n  lower:",
                            f"    flow_fraction: {upper}\n    ends: {{inlet: inlet, outlet: outlet}}\n  lower:")
    return text + f"    flow_fraction: {lower}\n"


@pytest.mark.parametrize("upper, lower, sum_shown", [
    ("0.5", "0.5", None),      # the usual split of a dual-tube meter: no warning
    ("1/3", "2/3", None),      # exact in expressions; the sum differs from 1 by round-off (1e-16)
    ("0.7", "0.2", "0.9"),     # a tenth of the flow lost
    ("1", "1", "2"),           # twice the flow
    ("0.4999", "0.5", "0.9999"),  # 1e-4 off: above the loader's tolerance of 1e-6
])
def test_flow_fractions_of_parallel_tubes(cmfm, tmp_path, upper, lower, sum_shown):
    path = tmp_path / "parallel.yaml"
    path.write_text(parallel_tubes(upper, lower))
    status, out, err = run(cmfm, "check", path, "--strict")
    if sum_shown is None:
        assert status == 0, err
        assert "flow continuity" not in err
    else:
        assert status == 2 and f"add up to {sum_shown}, not 1" in err, err


def test_three_way_split_at_a_junction_balances(cmfm, tmp_path):
    """A feed splits into three thirds (1/3 each, also 0.333333 typed with six digits: off by
    1e-6, at the tolerance) that join again: no warning."""
    text = (BAD / "input_warnings" / "flow_junction_loses_a_tenth.yaml").read_text()
    text = text.replace("flow_fraction: 0.7", "flow_fraction: 1/3").replace("flow_fraction: 0.2", "flow_fraction: 1/3")
    third = """  middle:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [0, 0.1, 0], [1, 0.1, 0], [1, 0, 0]]
    max_element_length: 0.05
    flow_fraction: FRACTION
    ends: {inlet: split, outlet: join}
"""
    for fraction in ("1/3", "0.3333333"):
        path = tmp_path / "three.yaml"
        path.write_text(text.replace("flow_fraction: 1/3", f"flow_fraction: {fraction}") + third.replace("FRACTION", fraction))
        status, out, err = run(cmfm, "check", path, "--strict")
        assert status == 0 and "flow continuity" not in err, (fraction, err)


def test_single_tube_with_half_the_flow_warns(cmfm, tmp_path):
    """One tube that carries half the flow: the meter's inlet does not carry the whole flow."""
    path = tmp_path / "half.yaml"
    path.write_text(model_text(**{"    max_element_length:": "    flow_fraction: 0.5\n    max_element_length:"}))
    status, out, err = run(cmfm, "check", path)
    assert status == 0 and "open tube inlets ('pipe.0' 0.5)" in err and "add up to 0.5, not 1" in err, err


def test_the_examples_have_no_flow_warning(cmfm):
    for example in sorted((ROOT / "examples").glob("*.yaml")):
        status, out, err = run(cmfm, "check", example, "--strict")
        assert status == 0 and "flow continuity" not in err, (example.name, err)


# ---------------------------------------------------------------------------------------------
# The evaluation loader's share of the shared fixes (src/io/yaml_reader.hpp)
# ---------------------------------------------------------------------------------------------

def test_evaluation_corpus_is_there():
    assert len(BAD_EVALUATIONS) >= 5


@pytest.mark.parametrize("path", BAD_EVALUATIONS, ids=[p.name for p in BAD_EVALUATIONS])
def test_bad_evaluation_input(cmfm_control, path):
    meta = header(path)
    status, out, err = run(cmfm_control, path)
    assert_error_at(status, out, err, path, int(meta["expect-line"][0]), int(meta["expect-column"][0]),
                    meta["expect"][0])


# ---------------------------------------------------------------------------------------------
# Line endings and empty files (both loaders)
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("newline", ["\r", "\r\n"], ids=["cr", "crlf"])
def test_model_with_cr_line_endings_reads_as_with_lf(cmfm, tmp_path, newline):
    lf = tmp_path / "lf.yaml"
    lf.write_bytes(EXAMPLE.read_bytes())
    other = tmp_path / "other.yaml"
    other.write_bytes(EXAMPLE.read_bytes().replace(b"\n", newline.encode()))
    status_lf, out_lf, err_lf = run(cmfm, "modes", lf, "--json")
    status, out, err = run(cmfm, "modes", other, "--json")
    assert status == status_lf == 0, err
    assert json.loads(out)["modes"] == json.loads(out_lf)["modes"]


@pytest.mark.parametrize("newline", ["\r", "\r\n"], ids=["cr", "crlf"])
def test_error_position_with_cr_line_endings(cmfm, tmp_path, newline):
    """An error on line N is reported at line N whatever ends the lines."""
    text = model_text(**{"  steel: {E: 200e9": "  steel: {E: -200e9"})
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "E: -200e9" in l)
    column = text.splitlines()[line - 1].index("-200e9") + 1
    path = tmp_path / "bad.yaml"
    path.write_bytes(text.replace("\n", newline).encode())
    assert_error_at(*run(cmfm, "check", path), path, line, column, "must be positive")


@pytest.mark.parametrize("newline", ["\r", "\r\n"], ids=["cr", "crlf"])
def test_evaluation_with_cr_line_endings(cmfm_control, tmp_path, newline):
    text = CONTROL_EXAMPLE.read_text()
    path = tmp_path / "cr.yaml"
    path.write_bytes(text.replace("\n", newline).encode())
    status, out, err = run(cmfm_control, path)
    assert status == 0, err
    # An error on line N is reported there.
    bad = text.replace("actuation_hz: 87", "actuation_hz: -87", 1)
    line = next(i for i, l in enumerate(bad.splitlines(), 1) if "actuation_hz: -87" in l)
    path.write_bytes(bad.replace("\n", newline).encode())
    assert_error_at(*run(cmfm_control, path), path, line, len("actuation_hz: ") + 1, "must be positive")


@pytest.mark.parametrize("content", ["", "\n\n", "# a comment\n", "\r\r", "---\n", "---\n...\n"],
                         ids=["nothing", "newlines", "comment", "cr", "marker", "markers"])
def test_empty_files_are_reported_at_1_1(cmfm, cmfm_control, tmp_path, content):
    path = tmp_path / "empty.yaml"
    path.write_bytes(content.encode())
    assert_error_at(*run(cmfm, "check", path), path, 1, 1, "the file is empty")
    assert_error_at(*run(cmfm_control, path), path, 1, 1, "the file is empty")


def test_null_document_is_reported_at_1_1(cmfm, cmfm_control, tmp_path):
    path = tmp_path / "null.yaml"
    path.write_text("~\n")
    assert_error_at(*run(cmfm, "check", path), path, 1, 1, "null value")
    assert_error_at(*run(cmfm_control, path), path, 1, 1, "null value")


def test_end_marker_with_only_comments_after_it_is_accepted(cmfm, tmp_path):
    path = tmp_path / "ended.yaml"
    path.write_text(EXAMPLE.read_text() + "...\n# the end\n\n")
    status, out, err = run(cmfm, "check", path)
    assert status == 0, err


# ---------------------------------------------------------------------------------------------
# Decimal commas: every numeric field goes through the same evaluation, commas inside a function
# call's arguments stay allowed
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("written, hint", [
    ('"0,25"', "0.25?"), ("0,25", "0.25?"), ("'7,8e3'", "7.8e3?"), ("2*0,5", "2*0.5?"), ("(1,5)", "(1.5)?"),
])
def test_decimal_comma_in_a_parameter(cmfm, tmp_path, written, hint):
    text = model_text(**{"  L: 1.0": f"  L: {written}"})
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith(f"  L: {written}"))
    path = tmp_path / "comma.yaml"
    path.write_text(text)
    status, out, err = run(cmfm, "check", path)
    assert_error_at(status, out, err, path, line, 6, hint)
    assert "comma" in err


def test_commas_between_function_arguments_are_allowed(cmfm, tmp_path):
    """min(2, 1) is 1: the first mode of a 1 m pipe, as with L: 1.0."""
    path = tmp_path / "min.yaml"
    path.write_text(model_text(**{"  L: 1.0": "  L: min(2, max(0.5, 1))"}))
    reference = json.loads(run(cmfm, "modes", EXAMPLE, "--json")[1])["modes"][0]["frequency_hz"]
    status, out, err = run(cmfm, "modes", path, "--json")
    assert status == 0, err
    assert json.loads(out)["modes"][0]["frequency_hz"] == pytest.approx(reference, rel=1e-12)


def test_decimal_comma_in_a_vector_component(cmfm, tmp_path):
    """In a flow sequence a comma separates items: [0, "0,5", 0] has one quoted component."""
    text = model_text(**{"    path: [[0, 0, 0], [L, 0, 0]]": '    path: [[0, 0, 0], [L, "0,5", 0]]'})
    line = next(i for i, l in enumerate(text.splitlines(), 1) if '"0,5"' in l)
    path = tmp_path / "vector.yaml"
    path.write_text(text)
    column = text.splitlines()[line - 1].index('"0,5"') + 1
    assert_error_at(*run(cmfm, "check", path), path, line, column, "0.5?")


# ---------------------------------------------------------------------------------------------
# --set takes the file's expressions
# ---------------------------------------------------------------------------------------------

def first_frequency(cmfm, *args):
    status, out, err = run(cmfm, "modes", EXAMPLE, "--json", *args)
    assert status == 0, err
    return json.loads(out)["modes"][0]["frequency_hz"]


def test_set_takes_an_expression_of_parameters(cmfm):
    """--set D=L/50 with L = 1 m is D = 20 mm: the same model as --set D=0.02 (and sqrt(4e-4))."""
    reference = first_frequency(cmfm, "--set", "D=0.02")
    assert first_frequency(cmfm, "--set", "D=L/50") == pytest.approx(reference, rel=1e-12)
    assert first_frequency(cmfm, "--set", "D=sqrt(4e-4)") == pytest.approx(reference, rel=1e-12)
    # D (20 mm) differs from the file's 10 mm: the override took effect.
    assert reference != pytest.approx(first_frequency(cmfm), rel=1e-3)


def test_set_sees_only_the_parameters_above_it(cmfm):
    """As in the file, L (the first parameter) cannot use D, defined below it."""
    status, out, err = run(cmfm, "check", EXAMPLE, "--set", "L=50*D")
    assert status == 2 and err.startswith("error: --set L=50*D: ") and "defined above 'L'" in err, err


@pytest.mark.parametrize("setting, expected", [
    ("L=half", "cannot evaluate 'half'"),
    ("L=0,5", "0.5?"),
    ("L=1/0", "not finite"),
    ("D=Ll/50", "did you mean the parameter 'L'"),  # D sees L, defined above it
    ("L=", "gives no value"),
])
def test_bad_set_expression_names_the_option(cmfm, setting, expected):
    status, out, err = run(cmfm, "check", EXAMPLE, "--set", setting)
    assert status == 2 and out == "", err
    first = err.splitlines()[0]
    assert first.startswith(f"error: --set {setting}: "), first
    assert expected in first, first
    assert ".yaml:" not in first, first

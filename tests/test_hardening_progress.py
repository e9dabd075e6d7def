"""Progress of long jobs when stderr is not a terminal (issue 13, section 3: a job that does not end
within 20 s must report progress). A harness or a log sees plain lines once a stage has run for
5 s, then every 5 s; CMFM_PROGRESS_SECONDS sets the interval, and 0 shows every step, so that a
short example can stand in for a long job here. A run shorter than the interval leaves stderr empty
(conftest.py sets a long interval for every suite, so that runs slowed by the sanitizers keep their
stderr as the tests expect)."""
import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "window_cmfm.yaml"


def run(cmfm, *args, seconds="1000"):
    """Runs with the progress interval `seconds` (1000: a run of the examples is short against it,
    also under the sanitizers, where an evaluation takes more than the default 5 s)."""
    environment = dict(os.environ)
    environment["CMFM_PROGRESS_SECONDS"] = seconds
    return subprocess.run([cmfm, *args], capture_output=True, text=True, timeout=120, env=environment)


def test_a_long_stage_reports_plain_progress_lines(cmfm):
    quiet = run(cmfm, "check", str(EXAMPLE))
    logged = run(cmfm, "check", str(EXAMPLE), seconds="0")
    assert quiet.returncode == logged.returncode == 0, logged.stderr
    assert quiet.stderr == ""
    lines = logged.stderr.splitlines()
    assert any(line.startswith("[cmfm] assembling: elements ") and line.endswith(" s") for line in lines), lines
    # The eigensolver's running count (the mechanism and stability checks).
    assert any("solves" in line for line in lines), lines
    # Plain lines, no terminal control sequences; the report itself is unchanged.
    assert "\033" not in logged.stderr and "\r" not in logged.stderr
    assert logged.stdout == quiet.stdout


def test_an_unreadable_interval_is_the_default(cmfm):
    # The default is 5 s: `cmfm check` of the example takes far less (also under the sanitizers).
    result = run(cmfm, "check", str(EXAMPLE), seconds="soon")
    assert result.returncode == 0 and result.stderr == "", result.stderr


def test_cmfm_control_reports_its_strategies(cmfm_control):
    evaluation = ROOT / "examples" / "control" / "window_platform.yaml"
    quiet = run(cmfm_control, str(evaluation))
    logged = run(cmfm_control, str(evaluation), seconds="0")
    assert quiet.returncode == logged.returncode == 0, logged.stderr
    assert quiet.stderr == ""
    lines = logged.stderr.splitlines()
    assert any(line.startswith("[cmfm] evaluating ") and ": closing strategies " in line for line in lines), lines
    assert any(": responses " in line for line in lines), lines
    assert logged.stdout == quiet.stdout

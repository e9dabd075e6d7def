# pytest configuration for the command-line tests (tests/test_cli.py, tests/test_control_cli.py).
#
# The cmfm binary is given by --cmfm PATH or by the environment variable CMFM_BIN; CTest passes
# --cmfm $<TARGET_FILE:cmfm_app> (tests/cli_tests.cmake), and likewise the other programs.
import os

import pytest

# The programs print progress lines on a non-terminal stderr once a stage has run 5 s; under the
# sanitizers a run of an example can take that long, and many tests expect an empty stderr. A long
# interval keeps them independent of the machine's speed (test_hardening_progress.py tests the
# lines themselves with its own intervals).
os.environ.setdefault("CMFM_PROGRESS_SECONDS", "1000")


def pytest_addoption(parser):
    parser.addoption("--cmfm", action="store", default=None, help="path of the cmfm executable (default: $CMFM_BIN)")
    parser.addoption("--cmfm-control", action="store", default=None,
                     help="path of the cmfm-control executable (default: $CMFM_CONTROL_BIN)")
    parser.addoption("--window-tube-modes", action="store", default=None,
                     help="path of the C++ example window_tube_modes (default: $WINDOW_TUBE_MODES_BIN)")


def executable(request, option, variable, name):
    path = request.config.getoption(option) or os.environ.get(variable)
    if not path:
        pytest.fail(f"give the {name} executable with {option} PATH or {variable}=PATH", pytrace=False)
    path = os.path.abspath(path)
    if not os.access(path, os.X_OK):
        pytest.fail(f"{name} executable '{path}' does not exist or is not executable", pytrace=False)
    return path


@pytest.fixture(scope="session")
def cmfm(request):
    return executable(request, "--cmfm", "CMFM_BIN", "cmfm")


@pytest.fixture(scope="session")
def cmfm_control(request):
    return executable(request, "--cmfm-control", "CMFM_CONTROL_BIN", "cmfm-control")


@pytest.fixture(scope="session")
def window_tube_modes(request):
    return executable(request, "--window-tube-modes", "WINDOW_TUBE_MODES_BIN", "window_tube_modes")

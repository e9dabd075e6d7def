"""Command-line errors of cmfm: every bad option value, unknown option, missing or extra argument
and unknown command is `error: --option VALUE: problem. fix` on stderr, exit 2, nothing on stdout
and no file position; the bounded sweeps and frequency responses; a closed pipe; includes whose
path the system cannot resolve (docs/model-format.md, command-line errors and limits).

Run:  python -m pytest -q tests/test_hardening_cli_errors.py --cmfm build/apps/cmfm \
          --cmfm-control build/apps/cmfm-control
"""
import os
import pathlib
import re
import subprocess
import time

import pytest

from cli_support import run

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
PIPE = ROOT / "examples" / "straight_pipe.yaml"
WINDOW = ROOT / "examples" / "window_cmfm.yaml"
# A file position as the model-file errors print it (FILE:LINE:COLUMN): a command-line error has none.
POSITION = re.compile(r"\.yaml:\d+:\d+")


def command_line_error(result, option_and_value):
    """Asserts the required form of a command-line error naming `option_and_value`; returns stderr."""
    status, out, err = result
    assert status == 2, err
    assert out == ""
    assert err.startswith(f"error: {option_and_value}: "), err
    assert err.count("\n") == 1, err  # one line: problem and fix, no "Run with --help" block
    assert not POSITION.search(err), err
    assert "Could not convert" not in err and "Run with --help" not in err
    return err


# F10: CLI11's own conversion errors, counts and unknown options.
@pytest.mark.parametrize("value", ["abc", "3.5", "1e3", "99999999999999999999", ""])
def test_a_mode_that_is_not_a_whole_number_names_the_option(cmfm, value):
    err = command_line_error(run(cmfm, "coriolis", WINDOW, "--mode", value, "--sensors", "s1,s2"),
                             f"--mode {value}")
    assert "whole number" in err or "too large" in err


@pytest.mark.parametrize("args,named", [
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "s1,s2", "--basis", "x"], "--basis x"),
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "s1,s2", "--correction", "ten"], "--correction ten"),
    (["sweep", PIPE, "--flow", "0:1:3", "--count", "nan"], "--count nan"),
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "s1,s2", "--flow", "abc"], "--flow abc"),
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act", "-o", "-", "--modes", "2.5"], "--modes 2.5"),
])
def test_values_cli11_cannot_convert_name_the_option_and_value(cmfm, args, named):
    command_line_error(run(cmfm, *args), named)


@pytest.mark.parametrize("value", ["-1", "0"])
def test_a_count_below_one_is_refused_with_the_bound(cmfm, value):
    err = command_line_error(run(cmfm, "modes", PIPE, "--count", value), f"--count {value}")
    assert "at least 1" in err
    assert "1797693" not in err  # not CLI11's range to the largest double


def test_an_unknown_option_is_named(cmfm):
    status, out, err = run(cmfm, "modes", PIPE, "--bogus")
    assert (status, out) == (2, "")
    assert err.startswith("error: --bogus: not expected"), err
    assert "cmfm modes --help" in err


def test_an_extra_argument_is_named(cmfm):
    status, out, err = run(cmfm, "modes", PIPE, "extra.yaml")
    assert (status, out) == (2, "")
    assert err.startswith("error: extra.yaml: not expected"), err


def test_a_missing_model_is_named(cmfm):
    status, out, err = run(cmfm, "modes")
    assert (status, out) == (2, "")
    assert err.startswith("error: MODEL: is missing"), err


def test_an_unknown_command_is_named_with_the_commands(cmfm):
    status, out, err = run(cmfm, "bogus", PIPE)
    assert (status, out) == (2, "")
    assert err.startswith("error: bogus: is not a command"), err
    for command in ["check", "modes", "export", "coriolis", "sweep", "statespace", "frf", "percussion"]:
        assert command in err
    assert "A subcommand is required" not in err


def test_help_still_works(cmfm):
    status, out, _ = run(cmfm, "--help")
    assert status == 0 and "modes" in out
    status, out, _ = run(cmfm, "sweep", "--help")
    assert status == 0 and "2 to 2000" in out and "2 to 500" in out


# F11: command-line values named by their option, not placed at MODEL:1:1.
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "1e400", ""])
def test_a_flow_that_is_not_finite_names_the_option(cmfm, value):
    err = command_line_error(run(cmfm, "modes", PIPE, "--flow", value), f"--flow {value}")
    assert "finite" in err


@pytest.mark.parametrize("args,named,entity", [
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "s1,zz"], "--sensors s1,zz", "'zz'"),
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "act1,act2"], "--sensors act1,act2", "'act1'"),
    (["frf", WINDOW, "--in", "zz", "--out", "y_act", "--f", "100:200:3", "--modes", "4"], "--in zz", "'zz'"),
    (["frf", WINDOW, "--in", "M_act", "--out", "zz", "--f", "100:200:3", "--modes", "4"], "--out zz", "'zz'"),
    (["statespace", WINDOW, "--inputs", "s1", "--outputs", "y_act", "-o", "-", "--modes", "4"],
     "--inputs s1", "'s1'"),
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "act1", "-o", "-", "--modes", "4"],
     "--outputs act1", "'act1'"),
])
def test_an_unknown_name_is_named_by_its_option(cmfm, args, named, entity):
    err = command_line_error(run(cmfm, *args), named)
    assert entity in err


def test_a_density_below_zero_names_the_option(cmfm):
    err = command_line_error(run(cmfm, "sweep", PIPE, "--density", "-1:10:3"), "--density -1:10:3")
    assert "density" in err


# F12: one option with its value.
@pytest.mark.parametrize("args,named", [
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act", "-o", "-", "--modes", "-2"], "--modes -2"),
    (["coriolis", WINDOW, "--mode", "0", "--sensors", "s1,s2"], "--mode 0"),
    (["coriolis", WINDOW, "--mode", "-1", "--sensors", "s1,s2"], "--mode -1"),
    (["coriolis", WINDOW, "--mode", "1", "--count", "0", "--sensors", "s1,s2"], "--count 0"),
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "s1,s2", "--basis", "-5"], "--basis -5"),
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "s1,s2", "--correction", "-1"], "--correction -1"),
])
def test_a_bound_names_one_option_and_its_value(cmfm, args, named):
    err = command_line_error(run(cmfm, *args), named)
    assert " / " not in err.split(":")[0]


# F13: values that were accepted in silence.
@pytest.mark.parametrize("args,named", [
    (["sweep", PIPE, "--flow", "0:1:3", "--csv", ""], "--csv ''"),
    (["frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "100:200:3", "--csv", ""], "--csv ''"),
    (["coriolis", WINDOW, "--mode", "1", "--sensors", "s1,s1"], "--sensors s1,s1"),
    (["sweep", WINDOW, "--flow", "0:1:3", "--mode", "1", "--sensors", "s2,s2"], "--sensors s2,s2"),
    (["statespace", WINDOW, "--inputs", "M_act,M_act", "--outputs", "y_act", "-o", "-", "--modes", "4"],
     "--inputs M_act,M_act"),
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act,y_act", "-o", "-", "--modes", "4"],
     "--outputs y_act,y_act"),
])
def test_empty_and_repeated_values_are_refused(cmfm, args, named):
    command_line_error(run(cmfm, *args), named)


# F15/F14: directory outputs.
def test_standard_output_is_no_directory(cmfm, tmp_path):
    err = command_line_error(run(cmfm, "export", PIPE, "--matrices", "-", cwd=tmp_path), "--matrices -")
    assert "standard output" in err
    assert not (tmp_path / "-").exists()
    command_line_error(run(cmfm, "coriolis", WINDOW, "--mode", "1", "--sensors", "s1,s2", "--reduced", "-",
                           cwd=tmp_path), "--reduced -")
    assert not (tmp_path / "-").exists()


def test_a_dangling_link_is_refused_before_loading(cmfm, tmp_path):
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "missing")
    # A model that does not exist: the refusal comes before loading, or this error would be the
    # model's.
    err = command_line_error(run(cmfm, "export", tmp_path / "absent.yaml", "--matrices", link),
                             f"--matrices {link}")
    assert "symbolic link" in err
    assert link.is_symlink() and not (tmp_path / "missing").exists()


# F9: a pipe closed early is an I/O error (exit 3), not death by SIGPIPE (-13, status 141 in a shell).
@pytest.mark.parametrize("program_args", [
    ["frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "100:300:4000", "--modes", "4", "--csv", "-"],
])
def test_a_closed_pipe_is_an_io_error(cmfm, program_args):
    process = subprocess.Popen([cmfm, *map(str, program_args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.read(10)
    process.stdout.close()  # the reader goes away, as `| head -c 10` does
    err = process.stderr.read().decode()
    status = process.wait(timeout=60)
    assert status == 3, (status, err)
    assert "error" in err


def test_cmfm_control_ignores_sigpipe(cmfm_control):
    example = ROOT / "examples" / "control" / "ch3_two_mass.yaml"
    process = subprocess.Popen([cmfm_control, "--json", example], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()  # closed before the first write
    err = process.stderr.read().decode()
    status = process.wait(timeout=60)
    # With SIGPIPE ignored a write to the closed pipe fails (exit 3); an evaluation that fails
    # for another reason would be 1 or 2, and death by the signal -13.
    assert status == 3, (status, err)


# F8: include paths the system cannot resolve.
@pytest.mark.parametrize("include", ["x" * 300 + ".yaml", "a/" * 3000 + "x.yaml"])
def test_an_include_path_too_long_is_placed_at_the_include(cmfm, tmp_path, include):
    model = tmp_path / "model.yaml"
    text = PIPE.read_text().replace("cmfm_model: 1\n", f"cmfm_model: 1\ninclude: {include}\n", 1)
    model.write_text(text)
    line = text.splitlines().index(f"include: {include}") + 1
    status, out, err = run(cmfm, "check", model)
    assert (status, out) == (2, ""), err
    assert err.startswith(f"{model}:{line}:10: error: the include"), err[:200]
    assert "File name too long" in err
    assert "internal error" not in err


# F4: the sweep and frf bounds, refused at once.
@pytest.mark.parametrize("args,named,limit", [
    (["sweep", PIPE, "--flow", "0:14:100000"], "--flow 0:14:100000", "2000"),
    (["sweep", PIPE, "--density", "1:1000:501"], "--density 1:1000:501", "500"),
    (["frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "1:100:100000"], "--f 1:100:100000", "5000"),
])
def test_sweep_and_frf_lengths_are_bounded(cmfm, args, named, limit):
    start = time.monotonic()
    err = command_line_error(run(cmfm, *args, timeout=20), named)
    assert limit in err
    assert time.monotonic() - start < 5  # refused before loading, not after a long run


"""Output safety of cmfm and cmfm-control: atomic single files, atomic sets of files, paths that
are in the way, standard output as a file, the plot launcher, I/O failures (exit 3) and the catch
handlers at main (docs/model-format.md §17, docs/control-format.md).

Run:  python -m pytest -q tests/test_hardening_outputs.py --cmfm build/apps/cmfm \
          --cmfm-control build/apps/cmfm-control

A full disk is simulated without root: the program runs with RLIMIT_FSIZE small and SIGXFSZ
ignored, so that a write past the limit fails with EFBIG as one on a full disk fails with ENOSPC.
"""
import json
import os
import pathlib
import resource
import signal
import socket
import stat
import subprocess
import sys

import pytest

from cli_support import sanitized

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
EXAMPLE = ROOT / "examples" / "straight_pipe.yaml"
CONTROL = ROOT / "examples" / "control" / "ch3_two_mass.yaml"
MANIFEST = ".cmfm-manifest"
EXPORT_FILES = sorted(["M.mtx", "D.mtx", "K.mtx", "C1.mtx", "N2.mtx", "Np.mtx", "M12.mtx", "D12.mtx", "K12.mtx",
                       "C1_12.mtx", "N2_12.mtx", "Np_12.mtx", "R.mtx", "dofs.csv", "nodes.csv", "named_points.csv", "elements.csv", "B.mtx", "B12.mtx",
                       "C.mtx", "C12.mtx", "model.json", MANIFEST])


def run(program, *args, cwd=None, env=None, stdout=subprocess.PIPE, file_size_limit=None, timeout=120):
    """Runs a program (no terminal) and returns (status, stdout, stderr) as text."""
    def limit():
        # A "full disk": writes past the limit fail with EFBIG instead of killing the process.
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (file_size_limit, file_size_limit))

    process = subprocess.run([program, *map(str, args)], cwd=cwd, env=env, stdout=stdout, stderr=subprocess.PIPE,
                             timeout=timeout, preexec_fn=limit if file_size_limit else None)
    text = process.stdout.decode("utf-8", "replace") if process.stdout is not None else ""
    return process.returncode, text, process.stderr.decode("utf-8", "replace")


def start(program, *args):
    return subprocess.Popen([program, *map(str, args)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def snapshot(directory):
    """{name: bytes} of every entry of a directory (files only)."""
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


def leftovers(directory):
    """Temporary files or directories left anywhere under `directory`."""
    return sorted(str(p) for p in directory.rglob("*") if ".partial" in p.name)


def sweep_args(length, target):
    return ["sweep", EXAMPLE, "--set", f"L={length}", "--flow", "0:1:4", "--csv", target]


# ---- single files ------------------------------------------------------------------------------

def test_two_runs_racing_on_one_file_leave_wholly_one_result(cmfm, tmp_path):
    references = []
    for length in ("1.0", "0.8"):
        status, _, err = run(cmfm, *sweep_args(length, tmp_path / f"ref{length}.csv"))
        assert status == 0, err
        references.append((tmp_path / f"ref{length}.csv").read_bytes())
    assert references[0] != references[1]
    target = tmp_path / "out" / "sweep.csv"
    target.parent.mkdir()
    for _ in range(6):
        runs = [start(cmfm, *sweep_args(length, target)) for length in ("1.0", "0.8")]
        for process in runs:
            assert process.wait(timeout=120) == 0, process.stderr.read()
            process.stderr.close()
        assert target.read_bytes() in references
        assert os.listdir(target.parent) == ["sweep.csv"], "a temporary was left behind"


def test_a_symlink_planted_at_the_old_temporary_name_is_not_written_through(cmfm, tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n")
    target = tmp_path / "sweep.csv"
    planted = tmp_path / "sweep.csv.partial"  # the fixed name of earlier versions
    planted.symlink_to(victim)
    status, _, err = run(cmfm, *sweep_args("1.0", target))
    assert status == 0, err
    assert victim.read_text() == "keep me\n"
    assert planted.is_symlink() and os.readlink(planted) == str(victim)
    assert target.read_text().startswith("step,") or "," in target.read_text().splitlines()[0]


def test_a_symlink_at_the_target_is_replaced_not_written_through(cmfm, tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n")
    target = tmp_path / "sweep.csv"
    target.symlink_to(victim)
    status, _, err = run(cmfm, *sweep_args("1.0", target))
    assert status == 0, err
    assert victim.read_text() == "keep me\n"
    assert not target.is_symlink() and target.is_file()


def test_a_replaced_file_keeps_its_permissions(cmfm, tmp_path):
    target = tmp_path / "sweep.csv"
    target.write_text("old\n")
    target.chmod(0o640)
    status, _, err = run(cmfm, *sweep_args("1.0", target))
    assert status == 0, err
    assert stat.S_IMODE(target.stat().st_mode) == 0o640 and target.read_text() != "old\n"


def character_device(tmp_path):
    """A char device in tmp_path (a copy of /dev/null's numbers) when allowed, else /dev/null."""
    node = tmp_path / "device"
    try:
        os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        return node
    except PermissionError:
        return pathlib.Path("/dev/null")


@pytest.mark.parametrize("kind", ["fifo", "device", "directory", "socket"])
def test_an_output_file_that_is_not_a_regular_file_is_refused_and_kept(cmfm, tmp_path, kind):
    if kind == "socket":
        target = tmp_path / "out.csv"
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(target))
        check, text = stat.S_ISSOCK, "a socket"
    elif kind == "fifo":
        target = tmp_path / "out.csv"
        os.mkfifo(target)
        check, text = stat.S_ISFIFO, "FIFO"
    elif kind == "device":
        target = character_device(tmp_path)
        check, text = stat.S_ISCHR, "a device"
    else:
        target = tmp_path / "out.csv"
        target.mkdir()
        check, text = stat.S_ISDIR, "a directory"
    for args in (sweep_args("1.0", target),
                 ["frf", EXAMPLE, "--in", "a0.y", "--out", "middle_y", "--f", "1:10:3", "--csv", target]):
        status, out, err = run(cmfm, *args, timeout=20)
        assert status == 2, err
        assert out == "" and err.startswith(f"error: "), err
        assert text in err and "not a regular file" in err, err
        assert check(os.lstat(target).st_mode), "the target was replaced"
    if kind != "device":
        assert not leftovers(tmp_path)


def test_statespace_into_a_fifo_or_a_directory_is_refused(cmfm, tmp_path):
    fifo, directory = tmp_path / "model.json", tmp_path / "model.mat"
    os.mkfifo(fifo)
    directory.mkdir()
    for target, kind in ((fifo, "a FIFO"), (directory, "a directory")):
        status, out, err = run(cmfm, "statespace", EXAMPLE, "--inputs", "a0.y", "--outputs", "middle_y", "-o",
                               target, timeout=20)
        assert status == 2 and err.startswith(f"error: -o {target}: could not be written: it is {kind}"), err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and os.listdir(directory) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="running as root: directory permissions do not stop writes")
def test_a_read_only_directory_is_an_io_error(cmfm, tmp_path):
    """A missing permission is a failed write (exit 3), not bad input: nothing is in the way."""
    directory = tmp_path / "read_only"
    directory.mkdir()
    directory.chmod(0o555)
    try:
        for name in ("model.json", "model.mat"):
            target = directory / name
            status, out, err = run(cmfm, "statespace", EXAMPLE, "--inputs", "a0.y", "--outputs", "middle_y",
                                   "-o", target)
            assert status == 3 and out == "", err
            assert f"file '{target}': error: could not be written: Permission denied" in err, err
        assert os.listdir(directory) == []
    finally:
        directory.chmod(0o755)


def test_a_full_disk_is_an_io_error_and_keeps_the_old_file(cmfm, tmp_path):
    """RLIMIT_FSIZE 2048 bytes: the sweep's CSV (about 4 kB) and the state space (JSON and .mat,
    tens of kB) cannot be written; exit 3, the I/O message, the old file as it was, no temporary."""
    cases = [(tmp_path / "sweep.csv", ["sweep", EXAMPLE, "--flow", "0:1:40"], "--csv")]
    for name in ("model.json", "model.mat"):
        cases.append((tmp_path / name, ["statespace", EXAMPLE, "--inputs", "a0.y", "--outputs", "middle_y"], "-o"))
    for target, args, option in cases:
        status, _, err = run(cmfm, *args, option, target)
        assert status == 0, err
        old = target.read_bytes()
        assert len(old) > 4096, f"{target.name} is too small for this test: {len(old)} bytes"
        status, out, err = run(cmfm, *args, option, target, file_size_limit=2048)
        assert status == 3, err
        assert f"file '{target}': error: could not be written: File too large" in err, err
        assert target.read_bytes() == old
        assert not leftovers(tmp_path)


# ---- standard output ---------------------------------------------------------------------------

def test_dash_writes_csv_and_state_space_json_to_standard_output(cmfm, tmp_path):
    status, _, err = run(cmfm, *sweep_args("1.0", tmp_path / "sweep.csv"))
    assert status == 0, err
    status, out, err = run(cmfm, *sweep_args("1.0", "-"))
    assert status == 0, err
    assert out == (tmp_path / "sweep.csv").read_text()
    args = ["statespace", EXAMPLE, "--inputs", "a0.y", "--outputs", "middle_y", "-o"]
    status, _, err = run(cmfm, *args, tmp_path / "model.json")
    assert status == 0, err
    status, out, err = run(cmfm, *args, "-")
    assert status == 0, err
    assert json.loads(out) == json.loads((tmp_path / "model.json").read_text())
    status, out, err = run(cmfm, "frf", EXAMPLE, "--in", "a0.y", "--out", "middle_y", "--f", "1:10:3", "--csv", "-")
    assert status == 0 and out.splitlines()[0].startswith("frequency_hz,") and len(out.splitlines()) == 4, err
    assert not list(tmp_path.glob("-*"))


def test_dash_and_json_together_are_refused(cmfm):
    status, out, err = run(cmfm, *sweep_args("1.0", "-"), "--json")
    assert status == 2 and out == "", err
    assert err.startswith("error: --csv -: and --json would both write to standard output"), err


def test_a_report_that_cannot_be_written_is_an_io_error(cmfm, cmfm_control):
    with open("/dev/full", "wb") as full:
        status, _, err = run(cmfm, "check", EXAMPLE, "--json", stdout=full)
        assert status == 3 and "standard output: error: could not be written: No space left on device" in err, err
        status, _, err = run(cmfm, *sweep_args("1.0", "-"), stdout=full)
        assert status == 3 and "standard output" in err, err
        status, _, err = run(cmfm_control, CONTROL, "--json", stdout=full)
        assert status == 3 and "standard output: error: could not be written" in err, err


def test_json_of_text_that_is_not_utf8_does_not_abort(cmfm, cmfm_control, tmp_path):
    """A file name with the byte 0xFF: --json writes U+FFFD for it instead of throwing."""
    for program, source, args in ((cmfm, EXAMPLE, ["check"]), (cmfm_control, CONTROL, [])):
        name = os.path.join(os.fsencode(tmp_path), b"model-\xff" + os.fsencode(source.suffix))
        with open(name, "wb") as copy:
            copy.write(source.read_bytes())
        process = subprocess.run([program, *args, name, "--json"], capture_output=True, timeout=60)
        assert process.returncode == 0, process.stderr
        document = json.loads(process.stdout.decode("utf-8"))
        assert "model-\ufffd" in document.get("model", document.get("file", ""))


# ---- command-line errors -----------------------------------------------------------------------

def test_command_line_errors_name_the_option_not_a_file_position(cmfm, cmfm_control, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("keep me\n")
    for program, args, expected in (
            (cmfm, ["sweep", EXAMPLE, "--flow", "0:1"], "error: --flow 0:1: is not START:STOP:COUNT"),
            (cmfm, ["export", EXAMPLE, "--matrices", blocker], f"error: --matrices {blocker}: could not be created"),
            (cmfm, ["export", EXAMPLE, "--matrices", blocker / "m"], f"error: --matrices {blocker / 'm'}: could not"),
            (cmfm, ["sweep", EXAMPLE, "--flow", "0:1:3", "--csv", tmp_path / "none" / "a.csv"],
             f"error: --csv {tmp_path / 'none' / 'a.csv'}: could not be written: its directory"),
            (cmfm_control, [CONTROL, "--csv", blocker], f"error: --csv {blocker}: could not be created"),
            (cmfm_control, [CONTROL, "--plot", blocker], f"error: --plot {blocker}: could not be created"),
            (cmfm_control, [CONTROL, "--set", "k2"], "error: --set k2: is not name=number")):
        status, out, err = run(program, *args, timeout=30)
        assert status == 2 and out == "", err
        assert err.startswith(expected), err
        assert ".yaml:1:1" not in err, err
    assert blocker.read_text() == "keep me\n" and sorted(os.listdir(tmp_path)) == ["file"]


# ---- sets of files -----------------------------------------------------------------------------

def export_args(length, directory):
    return ["export", EXAMPLE, "--set", f"L={length}", "--matrices", directory]


def test_two_exports_racing_on_one_directory_leave_wholly_one_set(cmfm, tmp_path):
    references = []
    for length in ("1.0", "0.8"):
        status, _, err = run(cmfm, *export_args(length, tmp_path / f"ref{length}"))
        assert status == 0, err
        references.append(snapshot(tmp_path / f"ref{length}"))
        assert sorted(references[-1]) == EXPORT_FILES
    assert references[0]["K.mtx"] != references[1]["K.mtx"]
    race = tmp_path / "race"
    race.mkdir()
    target = race / "matrices"
    for _ in range(6):
        runs = [start(cmfm, *export_args(length, target)) for length in ("1.0", "0.8")]
        for process in runs:
            assert process.wait(timeout=120) == 0, process.stderr.read()
            process.stderr.close()
        assert snapshot(target) in references, "the directory mixes two exports"
        assert os.listdir(race) == ["matrices"], "a temporary directory was left behind"


def test_a_failure_half_way_leaves_the_old_set_intact(cmfm, tmp_path):
    """RLIMIT_FSIZE 8192: the first small matrices fit, K.mtx (tens of kB) does not."""
    target = tmp_path / "matrices"
    status, _, err = run(cmfm, *export_args("1.0", target))
    assert status == 0, err
    old = snapshot(target)
    assert min(len(data) for data in old.values()) < 8192 < len(old["K.mtx"])
    status, out, err = run(cmfm, *export_args("0.8", target), file_size_limit=8192)
    assert status == 3 and out == "", err
    assert "could not be written: File too large" in err, err
    assert snapshot(target) == old
    assert os.listdir(tmp_path) == ["matrices"]


def test_a_directory_with_files_cmfm_did_not_write_is_refused_and_kept(cmfm, cmfm_control, tmp_path):
    target = tmp_path / "out"
    target.mkdir()
    (target / "notes.txt").write_text("mine\n")
    for program, args in ((cmfm, export_args("1.0", target)),
                          (cmfm, ["coriolis", EXAMPLE, "--mode", "1", "--sensors", "middle_y,middle_y",
                                  "--reduced", target]),
                          (cmfm_control, [CONTROL, "--csv", target]),
                          (cmfm_control, [CONTROL, "--plot", target])):
        status, out, err = run(program, *args, timeout=30)
        assert status == 2 and out == "", err
        assert "holds files that cmfm did not write (notes.txt)" in err, err
        assert os.listdir(target) == ["notes.txt"] and (target / "notes.txt").read_text() == "mine\n"
    # A manifest does not make other files cmfm's: an earlier export plus one more file is refused.
    status, _, err = run(cmfm, *export_args("1.0", tmp_path / "m"))
    assert status == 0, err
    (tmp_path / "m" / "extra.mtx").write_text("mine\n")
    status, _, err = run(cmfm, *export_args("0.8", tmp_path / "m"))
    assert status == 2 and "(extra.mtx)" in err, err
    assert (tmp_path / "m" / "extra.mtx").read_text() == "mine\n"


def test_an_earlier_set_is_replaced_whole(cmfm, cmfm_control, tmp_path):
    """An export replaced by a reduced model: the directory holds the new set only."""
    target = tmp_path / "out"
    status, _, err = run(cmfm, *export_args("1.0", target))
    assert status == 0, err
    # The window example: the phase difference needs two different sensors (a pair of one is refused).
    status, _, err = run(cmfm, "coriolis", ROOT / "examples" / "window_cmfm.yaml", "--mode", "1", "--sensors",
                         "s1,s2", "--reduced", target)
    assert status == 0, err
    names = sorted(os.listdir(target))
    assert names == sorted(["K_red.mtx", "D_red.mtx", "C_red.mtx", "N2_red.mtx", "Np_red.mtx", "V.mtx", "F_dis.mtx",
                            "F_dis_C1.mtx", "reduced.json", MANIFEST])
    listed = [line for line in (target / MANIFEST).read_text().splitlines() if not line.startswith("#")]
    assert listed == sorted(set(names) - {MANIFEST})
    status, _, err = run(cmfm_control, CONTROL, "--csv", target)
    assert status == 0, err
    assert all(name.endswith(".csv") for name in os.listdir(target) if name != MANIFEST)
    assert os.listdir(tmp_path) == ["out"]


def test_a_manifest_cannot_make_cmfm_delete_outside_its_directory(cmfm, tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n")
    target = tmp_path / "out"
    target.mkdir()
    (target / MANIFEST).write_text(f"# planted\n../victim.txt\n{victim}\n")
    status, _, err = run(cmfm, *export_args("1.0", target))
    assert status == 0, err
    assert victim.read_text() == "keep me\n"
    assert sorted(os.listdir(target)) == EXPORT_FILES


def test_symlinks_planted_next_to_a_directory_are_not_followed(cmfm, tmp_path):
    victim = tmp_path / "victim"
    victim.mkdir()
    for name in ("matrices.partial", ".matrices.partial", "matrices.old"):
        (tmp_path / name).symlink_to(victim)
    status, _, err = run(cmfm, *export_args("1.0", tmp_path / "matrices"))
    assert status == 0, err
    assert os.listdir(victim) == []
    assert sorted(os.listdir(tmp_path / "matrices")) == EXPORT_FILES


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_an_output_directory_that_is_a_fifo_or_a_device_is_refused(cmfm, cmfm_control, tmp_path, kind):
    if kind == "fifo":
        target = tmp_path / "out"
        os.mkfifo(target)
    else:
        target = character_device(tmp_path)
    check = stat.S_ISFIFO if kind == "fifo" else stat.S_ISCHR
    for program, args in ((cmfm, export_args("1.0", target)), (cmfm_control, [CONTROL, "--csv", target])):
        status, out, err = run(program, *args, timeout=20)
        assert status == 2 and "could not be created" in err and "not a directory" in err, err
        assert check(os.lstat(target).st_mode)


def test_control_csv_failing_half_way_keeps_the_old_set(cmfm_control, tmp_path):
    target = tmp_path / "csv"
    status, _, err = run(cmfm_control, CONTROL, "--csv", target)
    assert status == 0, err
    old = snapshot(target)
    limit = min(len(data) for data in old.values() if data) + 1
    assert limit < max(len(data) for data in old.values())
    status, _, err = run(cmfm_control, CONTROL, "--csv", target, "--set", "k2=4", file_size_limit=limit)
    assert status == 3 and "File too large" in err, err
    assert snapshot(target) == old and os.listdir(tmp_path) == ["csv"]


# ---- the plot launcher -------------------------------------------------------------------------

RECORDER = """import json, os, sys
print("from the script")
with open(os.environ["RECORD"], "w") as out:
    json.dump(sys.argv, out)
"""

NASTY_NAMES = ["plots_$(touch X)", 'quote"d', "with space", "-leading", "semi;colon `touch Y`"]


@pytest.mark.parametrize("name", NASTY_NAMES)
def test_the_plot_script_gets_the_folder_as_one_argument_without_a_shell(cmfm_control, tmp_path, name):
    script = tmp_path / "recorder.py"
    script.write_text(RECORDER)
    record = tmp_path / "argv.json"
    work = tmp_path / "work"
    work.mkdir()
    env = dict(os.environ, CMFM_PLOT_SCRIPT=str(script), CMFM_PYTHON=sys.executable, RECORD=str(record))
    status, out, err = run(cmfm_control, CONTROL, f"--plot={name}", "--json", cwd=work, env=env)
    assert status == 0, err
    json.loads(out)  # the script's own output went to stderr, not into the report
    assert "from the script" in err
    argv = json.loads(record.read_text())
    assert argv[0] == str(script)
    spec = pathlib.PurePath(argv[1])
    assert spec.is_absolute() and spec.name == "transmissibility.plot.json", argv
    assert spec.parent.parent == work and spec.parent.name.startswith(f".{name}."), argv
    assert not (work / "X").exists() and not (tmp_path / "X").exists() and not (work / "Y").exists()
    assert (work / name / "transmissibility.plot.json").is_file()
    assert os.listdir(work) == [name]


def test_a_real_plot_in_a_folder_with_a_hostile_name(cmfm_control, tmp_path):
    folder = tmp_path / 'p $(touch X) "q"'
    status, _, err = run(cmfm_control, CONTROL, "--plot", folder,
                         env=dict(os.environ, CMFM_PYTHON=sys.executable), cwd=tmp_path)
    assert status == 0, err
    assert (folder / "transmissibility.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (tmp_path / "X").exists()
    assert sorted(os.listdir(tmp_path)) == [folder.name]


def test_a_plot_that_cannot_start_or_fails_keeps_the_old_folder(cmfm_control, tmp_path):
    target = tmp_path / "plots"
    status, _, err = run(cmfm_control, CONTROL, "--csv", target)
    assert status == 0, err
    old = snapshot(target)
    status, _, err = run(cmfm_control, CONTROL, "--plot", target,
                         env=dict(os.environ, CMFM_PYTHON=str(tmp_path / "no-such-python")))
    assert status == 1 and "the plotting script could not be started" in err and "No such file" in err, err
    broken = tmp_path / "broken.py"
    broken.write_text("import sys\nsys.exit(3)\n")
    status, _, err = run(cmfm_control, CONTROL, "--plot", target,
                         env=dict(os.environ, CMFM_PYTHON=sys.executable, CMFM_PLOT_SCRIPT=str(broken)))
    assert status == 1 and "the plotting script failed (exit status 3)" in err, err
    assert snapshot(target) == old
    assert sorted(os.listdir(tmp_path)) == ["broken.py", "plots"]


# ---- the catch handlers at main ----------------------------------------------------------------

def test_out_of_memory_is_a_message_and_exit_1_not_an_abort(cmfm, tmp_path):
    """A tube of 50000 elements under a 200 MB address-space limit: std::bad_alloc in the assembly."""
    if sanitized(cmfm):
        pytest.skip("AddressSanitizer reserves more address space than the limit")
    model = tmp_path / "long.yaml"
    model.write_text(EXAMPLE.read_text().replace("max_element_length: L/20", "max_element_length: L/50000"))

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (200 << 20, 200 << 20))

    process = subprocess.run([cmfm, "check", model], capture_output=True, text=True, timeout=60, preexec_fn=limit)
    assert process.returncode == 1, process.stderr
    assert "cmfm: error: out of memory" in process.stderr and "terminate" not in process.stderr


def test_an_exception_from_the_json_library_is_a_message_not_an_abort(cmfm_control, tmp_path):
    """A state-space file with the number 1e400 (beyond double): nlohmann::json throws
    out_of_range, which is not cmfm's own; the program reports it and exits non-zero."""
    source = ROOT / "examples" / "control"
    (tmp_path / "window_platform.yaml").write_text((source / "window_platform.yaml").read_text())
    text = (source / "window_state_space.json").read_text()
    (tmp_path / "window_state_space.json").write_text(text.replace("0.0", "1e400", 1))
    status, out, err = run(cmfm_control, tmp_path / "window_platform.yaml", "--json", timeout=60)
    assert status in (1, 2) and out == "", err
    assert "1e400" in err and "terminate" not in err, err


def test_a_symlink_to_a_directory_is_followed_and_kept(cmfm, tmp_path):
    """The set replaces the directory the link points to; the link stays a link."""
    real = tmp_path / "real"
    link = tmp_path / "link"
    status, _, err = run(cmfm, *export_args("1.0", real))
    assert status == 0, err
    old = snapshot(real)
    link.symlink_to(real)
    status, _, err = run(cmfm, *export_args("0.8", link))
    assert status == 0, err
    assert link.is_symlink() and os.readlink(link) == str(real)
    new = snapshot(real)
    assert sorted(new) == EXPORT_FILES and new["K.mtx"] != old["K.mtx"]
    assert sorted(os.listdir(tmp_path)) == ["link", "real"]

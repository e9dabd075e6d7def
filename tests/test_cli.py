"""Tests of the cmfm command-line program: the bad-model corpus, warnings, and CLI behaviour.

Run:  python3 -m pytest -q tests/test_cli.py --cmfm build/apps/cmfm   (or CMFM_BIN=...)

The corpus tests/bad_models/*.yaml: every file starts with comment lines

    # expect: <substring of the error message>        (required)
    # expect-line: N / # expect-column: C               (optional: the reported location)
    # expect-file: NAME                                 (optional: the location is in another file)
    # command: modes                                    (optional: the subcommand, default check)

and `cmfm COMMAND FILE` must exit with status 2, print nothing on stdout, and print
FILE:LINE:COLUMN: and the expected text on stderr. Files in subfolders (includes/, warnings/)
are helpers and warning cases, not corpus cases.
"""
import json
import math
import os
import pathlib
import random
import re
import subprocess

import numpy as np
import pytest

from cli_support import header, run

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
BAD = HERE / "bad_models"
EXAMPLE = ROOT / "examples" / "straight_pipe.yaml"
# A position in the model file, or for a command-line error the option it names ("error: --flow ...").
LOCATION = re.compile(r"\.yaml:\d+:\d+:|^error: --?[A-Za-z]", re.MULTILINE)
# The first line of a bad-input message: "FILE:LINE:COLUMN: error: ..."
ERROR_LINE = re.compile(r"^(?P<file>.*\.yaml):(?P<line>\d+):(?P<column>\d+): error: ")
CORPUS = sorted(BAD.glob("*.yaml"))


def assert_bad_input(status, out, err, expected=(), where=None):
    """Exit status 2, nothing on stdout, a file:line:column (or the option) and the expected texts on stderr."""
    assert status == 2, f"exit status {status}, expected 2; stderr:\n{err}"
    assert out == "", f"stdout should be empty, got:\n{out}"
    assert LOCATION.search(err), f"no FILE:LINE:COLUMN: on stderr:\n{err}"
    for text in expected:
        assert text in err, f"expected {text!r} in stderr:\n{err}"


# ---------------------------------------------------------------------------------------------
# 1. The corpus of malformed model files
# ---------------------------------------------------------------------------------------------

def test_corpus_is_large_enough():
    assert len(CORPUS) >= 40, f"only {len(CORPUS)} files in {BAD}"
    for path in CORPUS:
        with open(path, "rb") as f:
            assert f.readline().startswith(b"# expect: "), f"{path.name} does not start with '# expect: '"


@pytest.mark.parametrize("path", CORPUS, ids=[p.name for p in CORPUS])
def test_bad_model(cmfm, path):
    meta = header(path)
    command = meta.get("command", ["check"])[0]
    status, out, err = run(cmfm, command, path, timeout=60)
    assert status >= 0, f"cmfm crashed (signal {-status}); stderr:\n{err}"
    assert_bad_input(status, out, err, meta["expect"])
    first = err.splitlines()[0]
    match = ERROR_LINE.match(first)
    assert match, f"the first line of stderr is not 'FILE:LINE:COLUMN: error: ...':\n{err}"
    expected_file = meta.get("expect-file", [path.name])[0]
    assert pathlib.Path(match["file"]).name == expected_file, f"location in {match['file']}, expected {expected_file}"
    if "expect-line" in meta:
        assert int(match["line"]) == int(meta["expect-line"][0]), f"wrong line in: {first}"
    if "expect-column" in meta:
        assert int(match["column"]) == int(meta["expect-column"][0]), f"wrong column in: {first}"


def test_binary_garbage(cmfm, tmp_path):
    """Random bytes (fixed seed) are refused as bad input, not a crash."""
    rng = random.Random(1234)
    path = tmp_path / "garbage.yaml"
    path.write_bytes(bytes(rng.randrange(256) for _ in range(4096)))
    assert_bad_input(*run(cmfm, "check", path), ["binary control character"])


def test_printable_garbage(cmfm, tmp_path):
    """Random printable text (fixed seed) is refused as bad input, not a crash or a model."""
    rng = random.Random(99)
    alphabet = "abcxyz019:-[]{},.'\"&*!|>#%@` \n"
    for trial in range(20):
        path = tmp_path / f"printable_{trial}.yaml"
        path.write_text("".join(rng.choice(alphabet) for _ in range(400)))
        status, out, err = run(cmfm, "check", path)
        assert status >= 0, f"crash on {path.read_text()!r}"
        assert_bad_input(status, out, err)


@pytest.mark.parametrize("opening,closing", [("[", "]"), ("{a: ", "}")], ids=["sequences", "mappings"])
def test_deep_nesting(cmfm, tmp_path, opening, closing):
    """100000 nested flow collections (200 kB) must be refused, not overflow the stack."""
    path = tmp_path / "deep.yaml"
    path.write_text("cmfm_model: 1\nnodes: " + opening * 100000 + "1" + closing * 100000 + "\n")
    assert_bad_input(*run(cmfm, "check", path), ["YAML"])


def test_huge_file_is_refused_quickly(cmfm, tmp_path):
    path = tmp_path / "huge.yaml"
    line = b"# " + b"x" * 1021 + b"\n"  # 1 KiB
    with open(path, "wb") as f:
        f.write(b"cmfm_model: 1\n")
        chunk = line * 1024  # 1 MiB
        for _ in range(65):
            f.write(chunk)
    assert path.stat().st_size > 64 << 20
    # Refused from its size before reading: the timeout is a hang guard, not a timing.
    status, out, err = run(cmfm, "check", path, timeout=20)
    assert_bad_input(status, out, err, ["more than the limit"])
    assert ":1:1:" in err


def test_set_unknown_parameter(cmfm):
    status, out, err = run(cmfm, "check", EXAMPLE, "--set", "LL=0.5")
    assert_bad_input(status, out, err, ["no parameter 'LL'", "did you mean 'L'"])
    # A command-line error names the option and has no file position.
    assert err.startswith("error: --set LL: "), err


def test_set_not_a_number(cmfm):
    status, out, err = run(cmfm, "check", EXAMPLE, "--set", "L=half")
    assert status == 2 and out == "" and "error: --set L=half: parameter 'L': cannot evaluate 'half'" in err, err


def test_missing_model_file(cmfm, tmp_path):
    status, out, err = run(cmfm, "check", tmp_path / "nothing.yaml")
    assert_bad_input(status, out, err, ["cannot read the model file"])


def test_check_misses_a_mechanism_that_modes_finds(cmfm):
    """A pin held by two collinear trusses (no fluid in the model): every diagonal of K is
    non-zero, so the assembly's zero-diagonal test passes and only an eigen-solution finds the
    zero mode. Both `cmfm modes` and `cmfm check` (which solves for the lowest modes) name it."""
    path = BAD / "mechanism_collinear_trusses_modes.yaml"
    for command in ("modes", "check"):
        status, out, err = run(cmfm, command, path)
        assert_bad_input(status, out, err, ["zero-frequency", "'pin' (ux,uy)"])


def included_parts(tmp_path, parts):
    """A model whose nodes (and what `parts` adds) are in an included file: a tube fixed at both
    ends in the main file, nodes 'ground' and 'tip' on lines 3 and 4 of parts.yaml."""
    (tmp_path / "parts.yaml").write_text(
        "cmfm_model: 1\nnodes:\n  ground: [0, 0.2, 0]\n  tip: [0, 0.5, 0]\n" + parts)
    main = tmp_path / "main.yaml"
    main.write_text(
        "cmfm_model: 1\ninclude: parts.yaml\nmaterials:\n  steel: {E: 200e9, nu: 0.3, density: 7800}\n"
        "sections:\n  pipe: {outer_diameter: 10e-3, wall: 1e-3}\nfluids:\n  water: {density: 1000}\n"
        "tubes:\n  pipe:\n    {section: pipe, material: steel, fluid: water, path: [[0, 0, 0], [1, 0, 0]],\n"
        "     max_element_length: 0.05, ends: {inlet: fixed, outlet: fixed}}\n")
    return main


def test_errors_at_a_node_of_an_included_file_are_placed_there(cmfm, tmp_path):
    """An error found after loading (a mechanism, a node both fixed and on the casing) names a node
    defined in an included file: it is reported at that node in that file, from the loaded file."""
    mechanism = included_parts(
        tmp_path,
        "elements:\n  strut: {type: truss, nodes: [ground, tip], section: pipe, material: steel}\n"
        "supports:\n  ground: all\n")
    status, out, err = run(cmfm, "check", mechanism)
    assert_bad_input(status, out, err, ["mechanism"])
    assert err.startswith(f"{tmp_path / 'parts.yaml'}:4:3: error: "), err
    both = included_parts(
        tmp_path,
        "elements:\n  strut: {type: beam, nodes: [ground, tip], section: pipe, material: steel}\n"
        "supports:\n  ground: all\ncasing: {attach: [ground]}\n")
    status, out, err = run(cmfm, "check", both)
    assert_bad_input(status, out, err, ["both attached to the casing and fixed"])
    assert err.startswith(f"{tmp_path / 'parts.yaml'}:3:3: error: node 'ground': "), err


# ---------------------------------------------------------------------------------------------
# 2. Warnings about implausible values
# ---------------------------------------------------------------------------------------------

WARNINGS = sorted((BAD / "warnings").glob("*.yaml"))


@pytest.mark.parametrize("path", WARNINGS, ids=[p.name for p in WARNINGS])
def test_warning(cmfm, path):
    expected = header(path)["warning"][0]
    status, out, err = run(cmfm, "check", path)
    assert status == 0, err
    assert "valid" in out
    match = re.search(r"(?P<file>\S+\.yaml):(?P<line>\d+):(?P<column>\d+): warning: (?P<text>.*)", err)
    assert match, f"no 'FILE:LINE:COLUMN: warning:' on stderr:\n{err}"
    assert pathlib.Path(match["file"]).name == path.name
    assert expected in match["text"], err
    # The location is the section's definition ('pipe: {outer_diameter: D, wall: t}').
    lines = path.read_text().splitlines()
    line, column = int(match["line"]), int(match["column"])
    assert lines[line - 1][column - 1:].startswith("{outer_diameter"), f"warning points at {lines[line - 1]!r} column {column}"

    # A 6 m tube also makes its 5 cm elements "shorter than half the diameter": a second,
    # consequent warning; the count is what the JSON reports, the same as the stderr lines.
    status, out, err = run(cmfm, "check", path, "--json")
    warning_lines = [l for l in err.splitlines() if ": warning: " in l]
    assert status == 0 and json.loads(out)["warnings"] == len(warning_lines) >= 1, err

    status, out, err = run(cmfm, "check", path, "--strict")
    assert_bad_input(status, out, err, [expected, "--strict"])


# ---------------------------------------------------------------------------------------------
# 3. CLI behaviour on the example
# ---------------------------------------------------------------------------------------------

def example_parameters(text=None, overrides=None):
    """The physical data of examples/straight_pipe.yaml, read from the file itself."""
    import yaml

    data = yaml.safe_load(text if text is not None else EXAMPLE.read_text())
    parameters = {}

    def value(v):
        return float(eval(str(v), {"__builtins__": {}}, dict(parameters)))

    for name, v in data["parameters"].items():
        parameters[name] = value(v)
    parameters.update(overrides or {})
    material = data["materials"]["steel"]
    section = data["sections"]["pipe"]
    fluid = data["fluids"]["water"]
    p = dict(parameters)
    p["E"] = value(material["E"])
    p["rho"] = value(material["density"])
    p["rho_f"] = value(fluid["density"])
    p["D"] = value(section["outer_diameter"])
    p["wall"] = value(section["wall"])
    p["mass_flow"] = value(data["operating_point"]["mass_flow"])
    d = p["D"] - 2 * p["wall"]
    p["A"] = math.pi / 4 * (p["D"] ** 2 - d ** 2)
    p["A_f"] = math.pi / 4 * d ** 2
    p["I"] = math.pi / 64 * (p["D"] ** 4 - d ** 4)
    return p


BETA_L = 4.730040744862704  # first root of cos(x) cosh(x) = 1 (clamped-clamped)


def clamped_clamped(p):
    """First frequency [Hz]: Euler-Bernoulli closed form with the fluid mass, and the Rayleigh
    estimate with the rotary inertia rho I of the tube wall (the fluid's is not modelled)."""
    m = p["rho"] * p["A"] + p["rho_f"] * p["A_f"]
    L = p["L"]
    f_eb = BETA_L ** 2 / (2 * math.pi) * math.sqrt(p["E"] * p["I"] / (m * L ** 4))
    # Rayleigh quotient with the Euler-Bernoulli mode shape: omega^2 = EI int phi''^2 /
    # (m int phi^2 + rho I int phi'^2), so f = f_eb / sqrt(1 + (rho I / m) int phi'^2 / int phi^2).
    x = np.linspace(0, L, 20001)
    b = BETA_L / L
    sigma = (math.cosh(BETA_L) - math.cos(BETA_L)) / (math.sinh(BETA_L) - math.sin(BETA_L))
    phi = np.cosh(b * x) - np.cos(b * x) - sigma * (np.sinh(b * x) - np.sin(b * x))
    dphi = b * (np.sinh(b * x) + np.sin(b * x) - sigma * (np.cosh(b * x) - np.cos(b * x)))
    trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy >= 2 / older
    ratio = trapezoid(dphi ** 2, x) / trapezoid(phi ** 2, x)
    f_rayleigh = f_eb / math.sqrt(1 + p["rho"] * p["I"] / m * ratio)
    return f_eb, f_rayleigh


def modes_json(cmfm, *args):
    status, out, err = run(cmfm, "modes", EXAMPLE, "--json", *args)
    assert status == 0, err
    assert err == "", f"stderr should be empty when not on a terminal, got:\n{err}"
    return json.loads(out)


def test_check_example(cmfm):
    status, out, err = run(cmfm, "check", EXAMPLE)
    assert status == 0, err
    assert err == "", f"stderr should be empty when not on a terminal, got:\n{err}"
    assert "valid" in out
    # 20 elements (max_element_length L/20), 21 nodes, both ends clamped: 19 x 6 free DOFs.
    assert re.search(r"nodes 21, elements 20 \(20 tube elements\), free DOFs 114", out), out
    assert "middle_y" in out


def test_check_json(cmfm):
    status, out, err = run(cmfm, "check", EXAMPLE, "--json")
    assert status == 0 and err == "", err
    doc = json.loads(out)
    for key in ["model", "nodes", "elements", "tube_elements", "dofs", "total_mass_kg", "fluid_mass_kg",
                "bounding_box_m", "mass_flow_kg_s", "pressure_pa", "warnings", "actuators", "sensors"]:
        assert key in doc, f"check --json lacks '{key}'"
    assert doc["nodes"] == 21 and doc["tube_elements"] == 20 and doc["dofs"] == 114
    p = example_parameters()
    assert doc["fluid_mass_kg"] == pytest.approx(p["rho_f"] * p["A_f"] * p["L"], rel=1e-12)
    assert doc["total_mass_kg"] == pytest.approx((p["rho"] * p["A"] + p["rho_f"] * p["A_f"]) * p["L"], rel=1e-12)
    assert doc["bounding_box_m"]["max"] == pytest.approx([p["L"], 0, 0])
    assert doc["mass_flow_kg_s"] == p["mass_flow"]
    assert doc["sensors"] == ["middle_y"] and doc["warnings"] == 0


def test_set_changes_the_model(cmfm):
    status, out, err = run(cmfm, "check", EXAMPLE, "--json", "--set", "L=0.5", "--set", "D=12e-3")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["bounding_box_m"]["max"][0] == pytest.approx(0.5)
    p = example_parameters(overrides={"L": 0.5, "D": 12e-3})
    assert doc["fluid_mass_kg"] == pytest.approx(p["rho_f"] * p["A_f"] * 0.5, rel=1e-12)


def test_modes_json_document(cmfm):
    doc = modes_json(cmfm)
    assert set(doc) >= {"model", "mass_flow_kg_s", "pressure_pa", "modes"}
    modes = doc["modes"]
    assert [m["index"] for m in modes] == list(range(1, 11))
    for m in modes:
        assert set(m) >= {"index", "frequency_hz", "omega_squared", "effective_mass", "dominant_direction", "dominant_share"}
        assert m["frequency_hz"] == pytest.approx(math.sqrt(m["omega_squared"]) / (2 * math.pi), rel=1e-12)
        assert set(m["effective_mass"]) == {"x", "y", "z", "Rx", "Ry", "Rz"}
    frequencies = [m["frequency_hz"] for m in modes]
    assert all(f > 0 for f in frequencies) and frequencies == sorted(frequencies)
    assert doc["mass_flow_kg_s"] == example_parameters()["mass_flow"]
    assert len(modes_json(cmfm, "--count", "3")["modes"]) == 3


def test_modes_table(cmfm):
    status, out, err = run(cmfm, "modes", EXAMPLE, "--count", "4")
    assert status == 0 and err == "", err
    assert len([line for line in out.splitlines() if re.match(r"\s+\d+\s+\d", line)]) == 4, out


def test_first_frequency_matches_closed_form(cmfm):
    """At zero flow the first mode is the clamped-clamped Euler-Bernoulli bending mode with the
    fluid's mass. Tolerance: rotary inertia lowers the frequency by about
    (rho I / 2 m) int phi'^2 / int phi^2 = 5e-5 here, and 20 cubic Hermite elements raise it
    by about (beta h)^4 / 1440 = 2e-6, so 0.5 % is a loose bound and the Rayleigh estimate
    with rotary inertia must agree to 1e-4."""
    p = example_parameters()
    f_eb, f_rayleigh = clamped_clamped(p)
    f1 = modes_json(cmfm, "--flow", "0")["modes"][0]["frequency_hz"]
    assert f1 == pytest.approx(f_eb, rel=5e-3)
    assert f1 < f_eb, "rotary inertia must lower the frequency below the Euler-Bernoulli value"
    assert f1 == pytest.approx(f_rayleigh, rel=1e-4)
    # The first two modes are the same bending mode in the y and z planes.
    f2 = modes_json(cmfm, "--flow", "0")["modes"][1]["frequency_hz"]
    assert f2 == pytest.approx(f1, rel=1e-9)


def test_flow_lowers_the_first_frequency(cmfm):
    """The operating point's 0.5 kg/s lowers f1 a little (u / u_c = 0.047, roughly
    f(u) / f(0) = sqrt(1 - (u / u_c)^2) for the first mode): between 0.01 % and 1 %."""
    f0 = modes_json(cmfm, "--flow", "0")["modes"][0]["frequency_hz"]
    f = modes_json(cmfm)["modes"][0]["frequency_hz"]
    assert 1e-4 < 1 - f / f0 < 1e-2


def test_length_scaling(cmfm):
    """f ~ 1 / L^2: halving L multiplies f1 by 4. The mesh scales with L (L/20), so the
    discretisation error cancels; the rotary-inertia correction grows as 1 / L^2 and changes
    the ratio by about 3 x 5e-5, so 0.5 % is loose and the Rayleigh estimate must agree to 1e-4."""
    f_long = modes_json(cmfm, "--flow", "0")["modes"][0]["frequency_hz"]
    f_short = modes_json(cmfm, "--flow", "0", "--set", "L=0.5")["modes"][0]["frequency_hz"]
    assert f_short / f_long == pytest.approx(4.0, rel=5e-3)
    _, r_long = clamped_clamped(example_parameters())
    _, r_short = clamped_clamped(example_parameters(overrides={"L": 0.5}))
    assert f_short / f_long == pytest.approx(r_short / r_long, rel=1e-4)


def read_exported(directory):
    import scipy.io

    def load(name):
        return scipy.io.mmread(str(directory / name)).toarray()

    return load


def test_export_matrices_reproduce_modes(cmfm, tmp_path):
    """Independent oracle: scipy.linalg.eigh on the exported K and M (and K + mdot^2 N2 for the
    operating point) reproduces `modes --json` to 1e-8 relative."""
    import scipy.linalg

    out_dir = tmp_path / "matrices"
    status, out, err = run(cmfm, "export", EXAMPLE, "--matrices", out_dir, "--json")
    assert status == 0 and err == "", err
    doc = json.loads(out)
    assert set(doc) >= {"model", "directory", "dofs", "files"}
    assert doc["dofs"] == 114
    for name in doc["files"]:
        assert (out_dir / name).is_file(), f"{name} listed but not written"
    assert sorted(p.name for p in out_dir.iterdir()) == sorted(doc["files"]), "unexpected files in the export"
    load = read_exported(out_dir)
    k, m, n2 = load("K.mtx"), load("M.mtx"), load("N2.mtx")
    assert k.shape == m.shape == (114, 114)
    assert np.allclose(k, k.T, rtol=0, atol=1e-12 * abs(k).max()) and np.allclose(m, m.T, rtol=0, atol=1e-12 * abs(m).max())
    dofs = (out_dir / "dofs.csv").read_text().splitlines()
    assert dofs[0] == "index,node,direction" and len(dofs) == 115

    def frequencies(stiffness, count):
        eigenvalues = scipy.linalg.eigh(stiffness, m, eigvals_only=True)
        return np.sqrt(eigenvalues[:count]) / (2 * np.pi)

    at_rest = [mode["frequency_hz"] for mode in modes_json(cmfm, "--flow", "0")["modes"]]
    np.testing.assert_allclose(at_rest, frequencies(k, len(at_rest)), rtol=1e-8)
    mdot = example_parameters()["mass_flow"]
    flowing = modes_json(cmfm)
    assert flowing["mass_flow_kg_s"] == mdot
    operating = k + mdot ** 2 * 0.5 * (n2 + n2.T)
    np.testing.assert_allclose([mode["frequency_hz"] for mode in flowing["modes"]], frequencies(operating, 10), rtol=1e-8)


def test_export_table_output(cmfm, tmp_path):
    status, out, err = run(cmfm, "export", EXAMPLE, "--matrices", tmp_path / "m")
    assert status == 0 and err == "", err
    assert "wrote 22 files (114 DOFs)" in out


def test_export_under_a_regular_file(cmfm, tmp_path):
    blocker = tmp_path / "not_a_directory"
    blocker.write_text("keep me\n")
    for target in [blocker / "matrices", blocker]:
        status, out, err = run(cmfm, "export", EXAMPLE, "--matrices", target)
        assert status == 2, err
        assert out == "" and "could not be created" in err, err
        assert blocker.read_text() == "keep me\n"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["not_a_directory"], "partial output left behind"


def test_export_failing_midway_leaves_no_partial_file(cmfm, tmp_path):
    """K.mtx cannot be replaced (a directory is in the way): exit 2, and no *.partial file."""
    out_dir = tmp_path / "matrices"
    (out_dir / "K.mtx").mkdir(parents=True)
    status, out, err = run(cmfm, "export", EXAMPLE, "--matrices", out_dir)
    assert status == 2, err
    assert out == "" and "K.mtx" in err, err
    assert not list(out_dir.glob("*.partial")), sorted(p.name for p in out_dir.iterdir())


def test_export_format(cmfm, tmp_path):
    status, out, err = run(cmfm, "export", EXAMPLE, "--matrices", tmp_path / "m", "--format", "hdf5")
    assert status == 2 and out == "" and "not a supported matrix format" in err, err
    assert not (tmp_path / "m").exists()


@pytest.mark.parametrize("command", [[], ["check"], ["modes"], ["export"], ["coriolis"], ["sweep"], ["statespace"], ["frf"],
                                     ["percussion"]])
def test_help(cmfm, command):
    status, out, err = run(cmfm, *command, "--help")
    assert status == 0, err
    assert "Usage" in out or "usage" in out.lower(), out
    if not command:
        for name in ("check", "modes", "export", "coriolis", "sweep", "statespace", "frf", "percussion"):
            assert name in out, name


@pytest.mark.parametrize(
    "args",
    [
        ["frobnicate", "x.yaml"],                         # unknown subcommand
        [],                                               # no subcommand
        ["check"],                                        # no model
        ["check", str(EXAMPLE), "--frobnicate"],          # unknown option
        ["modes", str(EXAMPLE), "--count", "0"],          # invalid value
        ["modes", str(EXAMPLE), "--count", "many"],
        ["export", str(EXAMPLE)],                         # --matrices is required
        ["check", str(EXAMPLE), str(EXAMPLE)],            # two models
    ],
    ids=["unknown-subcommand", "no-subcommand", "no-model", "unknown-option", "count-zero", "count-text",
         "export-without-matrices", "two-models"],
)
def test_bad_command_line(cmfm, args):
    status, out, err = run(cmfm, *args)
    assert status == 2, f"exit status {status} for {args}; stderr:\n{err}"
    assert err != ""


def test_json_with_warnings_keeps_stdout_clean(cmfm, tmp_path):
    """Warnings go to stderr; stdout stays one JSON document for every subcommand."""
    path = BAD / "warnings" / "diameter_6m.yaml"
    for args in (["check"], ["modes", "--count", "2"], ["export", "--matrices", tmp_path / "m"]):
        status, out, err = run(cmfm, args[0], path, *args[1:], "--json")
        assert status == 0, err
        json.loads(out)
        assert "warning:" in err and LOCATION.search(err), err


TWO_TUBES = """cmfm_model: 1
materials:
  steel: {E: 200e9, nu: 0.3, density: 7800}
sections:
  pipe: {outer_diameter: 6e-3, wall: 0.5e-3}
fluids:
  water: {density: 1000}
tubes:
  main:
    section: pipe
    material: steel
    fluid: water
    path: [[0, 0, 0], [0.2, 0, 0]]
    max_element_length: 0.01
    ends: {inlet: fixed, outlet: fixed}
    points:
      tee: {at: [0.1, 0, AT_Z]}
  branch:
    section: pipe
    material: steel
    fluid: water
    path: [[0.1, 0, 0], [0.1, 0, 0.1]]
    max_element_length: 0.01
    flow_fraction: 0  # a dead leg: the main tube's flow passes the tee (flow continuity)
    ends: {inlet: main.tee, outlet: fixed}
"""


def test_tube_end_on_a_named_point_of_another_tube(cmfm, tmp_path):
    """A branch starts on a named point of an earlier tube: one node, shared, no duplicate."""
    path = tmp_path / "tee.yaml"
    path.write_text(TWO_TUBES.replace("AT_Z", "0"))
    status, out, err = run(cmfm, "check", path, "--json")
    assert status == 0 and "warning" not in err, err
    doc = json.loads(out)
    # main: 21 nodes; branch: 11 nodes of which its inlet is main.tee (main.10).
    assert doc["nodes"] == 21 + 10 and doc["tube_elements"] == 30, doc


def test_at_point_off_the_mesh_warns_with_the_distance(cmfm, tmp_path):
    """`at:` snaps to the nearest node: silent on a node, a warning with the distance off it."""
    path = tmp_path / "tee.yaml"
    # 2 mm above the centre line: main.tee snaps to main.10; the branch inlet (at z = 0) is then
    # still at main.10's position, so the file stays valid.
    path.write_text(TWO_TUBES.replace("AT_Z", "0.002"))
    status, out, err = run(cmfm, "check", path)
    assert status == 0, err
    match = re.search(r"tee\.yaml:(\d+):(\d+): warning: (.*)", err)
    assert match, err
    line = path.read_text().splitlines()[int(match[1]) - 1]
    assert line[int(match[2]) - 1:].startswith("[0.1, 0, 0.002]"), line
    assert "snapped 0.002 m to node 'main.10'" in match[3] and "arc_length" in match[3], err
    status, out, err = run(cmfm, "check", path, "--strict")
    assert_bad_input(status, out, err, ["snapped 0.002 m", "--strict"])


def test_tube_end_on_an_unknown_point(cmfm, tmp_path):
    path = tmp_path / "tee.yaml"
    path.write_text(TWO_TUBES.replace("AT_Z", "0").replace("inlet: main.tee", "inlet: main.tea"))
    status, out, err = run(cmfm, "check", path)
    assert_bad_input(status, out, err, ["'main.tea' is neither a node nor a named tube point", "did you mean 'main.tee'?"])
    line = path.read_text().splitlines()[int(ERROR_LINE.match(err)["line"]) - 1]
    assert "main.tea" in line


def test_progress_on_a_terminal(cmfm):
    """On a terminal, stderr shows the stages, the assembly bar and the eigensolver's solve count,
    and ends with the line cleared; stdout keeps the table."""
    import pty
    leader, follower = pty.openpty()
    process = subprocess.Popen([cmfm, "modes", str(ROOT / "examples" / "window_cmfm.yaml"), "--count", "4"],
                               stdout=subprocess.PIPE, stderr=follower)
    os.close(follower)
    out, _ = process.communicate(timeout=120)
    chunks = []
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # EIO: the terminal's other end is closed
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(leader)
    err = b"".join(chunks).decode("utf-8", "replace")
    assert process.returncode == 0, err
    assert "undamped modes" in out.decode()
    assert "[cmfm] assembling" in err and "[cmfm] solving for 4 modes: eigensolver, 1 solves" in err, err
    assert err.endswith("\r\033[K"), repr(err[-40:])


# ---------------------------------------------------------------------------------------------
# Coriolis modes and sweeps (issue 4)
# ---------------------------------------------------------------------------------------------

TWO_DOF = ROOT / "examples" / "two_dof.yaml"
WINDOW = ROOT / "examples" / "window_cmfm.yaml"


def two_dof_closed_form():
    """Thesis App. B, Eq. B.13, B.23, B.27, B.30, B.32 from the parameters printed in the file."""
    import yaml
    p = yaml.safe_load(TWO_DOF.read_text())["parameters"]
    L, D, t, k, Lk, r = p["L"], p["D"], p["t"], p["k"], p["Lk"], p["r"]
    m = p["rho_s"] * math.pi / 4 * (D**2 - (D - 2 * t)**2) * L
    fluid = p["rho_f"] * math.pi / 4 * (D - 2 * t)**2 * L  # rho_f A_f L
    J = m * L**2 / 12
    w1 = math.sqrt(2 * k / (m + fluid))
    w2 = math.sqrt(0.5 * k * Lk**2 / (J + fluid * L**2 / 12))
    phi = 1e-5  # the file's operating point
    dphi1 = 2 * r * L / (J + fluid * L**2 / 12) * w1 / (w2**2 - w1**2) * phi
    dphi2 = 2 * L / (r * (m + fluid)) * w2 / (w2**2 - w1**2) * phi
    return w1, w2, dphi1, dphi1 / w1, dphi2, dphi2 / w2


@pytest.mark.parametrize("mode", [1, 2])
def test_coriolis_two_dof_matches_appendix_b(cmfm, mode):
    w1, w2, dphi1, dt1, dphi2, dt2 = two_dof_closed_form()
    status, out, err = run(cmfm, "coriolis", TWO_DOF, "--mode", mode, "--sensors", "s1,s2", "--method", "both", "--json")
    assert status == 0, err
    doc = json.loads(out)
    for key in ["modes", "phase_difference_rad", "time_lag_s", "sensitivity_s_per_kg_s", "sparse"]:
        assert key in doc, key
    # Frequencies at zero flow (B.13 is the no-flow condition; at 1e-5 kg/s the centrifugal term,
    # which App. B leaves out, moves them by 2e-8): exact for this model up to the water in the
    # 1e-9 m flow-closure stubs (2e-10 and 6e-10, see the file).
    status, out0, err = run(cmfm, "coriolis", TWO_DOF, "--mode", mode, "--sensors", "s1,s2", "--method", "both",
                            "--flow", "0", "--json")
    assert status == 0, err
    at_rest = json.loads(out0)
    for modes in (at_rest["modes"], at_rest["sparse"]["modes"]):
        assert modes[0]["frequency_hz"] == pytest.approx(w1 / (2 * math.pi), rel=1e-9)
        assert modes[1]["frequency_hz"] == pytest.approx(w2 / (2 * math.pi), rel=1e-9)
    # Eq. B.23/B.30 are first order in Phi; at 1e-5 kg/s the neglected terms are ~ dphi^2 ~ 1e-7.
    dphi, dt = (dphi1, dt1) if mode == 1 else (dphi2, dt2)
    assert doc["antiphase"] == (mode == 2)
    for result in (doc, doc["sparse"]):
        assert result["phase_difference_rad"] == pytest.approx(dphi, rel=1e-4)
        assert result["time_lag_s"] == pytest.approx(dt, rel=1e-4)
        assert result["sensitivity_s_per_kg_s"] == pytest.approx(dt / 1e-5, rel=1e-4)


def test_coriolis_window_projection_agrees_with_sparse(cmfm):
    status, out, err = run(cmfm, "coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s2", "--flow", "1e-5",
                           "--method", "both", "--correction", "10", "--json")
    assert status == 0, err
    doc = json.loads(out)
    # --correction N: two vectors per mode, K^-1 C1 v_i and K^-1 M K^-1 C1 v_i (README).
    assert doc["basis"] == {"undamped_modes": 20, "corrected_modes": 10, "correction_terms": 2,
                            "correction_vectors": 20, "size": 40}
    # Issue 4: 1e-6 on frequencies and 1e-4 on the time lag.
    assert doc["sparse"]["frequency_relative_difference"] < 1e-6
    assert doc["sparse"]["time_lag_relative_difference"] < 1e-4
    assert doc["antiphase"] is True and doc["time_lag_s"] > 0
    # Eq. 2.18-2.19: y_act sees the twist mode (3), y_cor the swing mode (1), not each other.
    act, cor = np.abs(doc["participation"]["y_act"]), np.abs(doc["participation"]["y_cor"])
    assert act[2] > 1e3 * act[0] and cor[0] > 1e3 * cor[2]


def test_coriolis_zero_flow_reports_the_small_flow_sensitivity(cmfm):
    """At zero flow the phase difference is zero and the sensitivity comes from a probe flow."""
    status, out, err = run(cmfm, "coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s2", "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert abs(doc["phase_difference_rad"]) < 1e-12
    status, out2, err = run(cmfm, "coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s2", "--flow", "1e-6", "--json")
    probe = json.loads(out2)
    assert doc["sensitivity_flow_kg_s"] == 1e-6
    assert doc["sensitivity_s_per_kg_s"] == pytest.approx(probe["time_lag_s"] / 1e-6, rel=1e-9)


def test_coriolis_reduced_export(cmfm, tmp_path):
    import scipy.io
    directory = tmp_path / "reduced"
    # --correction 0: the plain 20-mode basis (the default adds correction vectors).
    status, out, err = run(cmfm, "coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s2", "--reduced", directory,
                           "--correction", "0", "--json")
    assert status == 0, err
    doc = json.loads(out)
    k = np.asarray(scipy.io.mmread(directory / "K_red.mtx"))
    c = np.asarray(scipy.io.mmread(directory / "C_red.mtx"))
    f_dis = np.asarray(scipy.io.mmread(directory / "F_dis.mtx"))
    basis = np.asarray(scipy.io.mmread(directory / "V.mtx"))
    assert k.shape == c.shape == (20, 20) and f_dis.shape == (20, 6) and basis.shape[1] == 20
    # K_red = diag(omega_i^2) (Eq. 2.10) with the frequencies of `cmfm modes`.
    status, out, err = run(cmfm, "modes", WINDOW, "--count", "3", "--json")
    modes = json.loads(out)["modes"]
    # To 1e-7: both the Ritz values and V^T K V carry a round-off of eps max(K_jj / M_jj) ~ 2e-3
    # rad^2/s^2 in this finely meshed 0.7 mm tube, 3e-8 of omega_1^2.
    assert np.allclose(np.sqrt(np.diag(k)[:3]) / (2 * math.pi), [m["frequency_hz"] for m in modes], rtol=1e-7)
    assert np.abs(k - np.diag(np.diag(k))).max() < 1e-8 * np.abs(k).max()
    # C_red skew-symmetric between clamped ends (Eq. 2.11).
    assert np.abs(c + c.T).max() < 1e-10 * np.abs(c).max()
    reduced = json.loads((directory / "reduced.json").read_text())
    assert np.allclose(np.array(reduced["C_red"]), c, rtol=0, atol=1e-15 * np.abs(c).max())
    assert not list(directory.glob("*.partial"))


def straight_pipe_critical_flow():
    """u = 2 pi for a clamped-clamped pipe: Phi_cr = 2 pi sqrt(E I rho_f A_f) / L."""
    D, t, L = 10e-3, 1e-3, 1.0
    EI = 200e9 * math.pi / 64 * (D**4 - (D - 2 * t)**4)
    rho_a = 1000 * math.pi / 4 * (D - 2 * t)**2
    return 2 * math.pi * math.sqrt(EI * rho_a) / L


def test_sweep_finds_the_divergence_of_a_clamped_pipe(cmfm, tmp_path):
    csv = tmp_path / "campbell.csv"
    status, out, err = run(cmfm, "sweep", EXAMPLE, "--flow", "0:14:8", "--count", "4", "--csv", csv, "--json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["critical"]["kind"] == "divergence"
    # Issue 4 asks for 0.5 %; the 20-element pipe is within 1e-4 of the continuum (test_fluid).
    assert doc["critical"]["mass_flow_kg_s"] == pytest.approx(straight_pipe_critical_flow(), rel=5e-3)
    assert [s["stable"] for s in doc["steps"]] == [True] * 6 + [False] * 2
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("step,mass_flow_kg_s,track,frequency_hz,growth_rate_1_s")
    assert len(rows) == 1 + 8 * 4
    # The first mode falls with flow (Paidoussis: the centrifugal term softens a straight pipe).
    first = [s["modes"][0]["frequency_hz"] for s in doc["steps"][:6]]
    assert all(a > b for a, b in zip(first, first[1:]))


def test_sweep_table_reports_no_critical_flow_below_it(cmfm):
    status, out, err = run(cmfm, "sweep", EXAMPLE, "--flow", "0:5:3", "--count", "2")
    assert status == 0, err
    assert "critical: none in the swept range" in out


def test_sweep_over_density_follows_the_time_lag(cmfm):
    status, out, err = run(cmfm, "sweep", WINDOW, "--density", "1.2:998:3", "--set", "h_el=4e-3", "--count", "3",
                           "--mode", "3", "--sensors", "s1,s2", "--json")
    assert status == 0, err
    doc = json.loads(out)
    densities = [s["fluid_density_kg_m3"] for s in doc["steps"]]
    assert densities == pytest.approx([1.2, 499.6, 998])
    # Water lowers every frequency (fluid mass); the window's flow is zero, so no phase difference.
    f3 = [s["modes"][2]["frequency_hz"] for s in doc["steps"]]
    assert f3[0] > f3[1] > f3[2]
    assert doc["critical"] is None


@pytest.mark.parametrize("args, expected", [
    (["coriolis", WINDOW, "--mode", "3", "--sensors", "s1"], "two output names"),
    (["coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s3"], "did you mean 's1'"),
    (["coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s2", "--method", "fast"], "use projection, sparse or both"),
    (["coriolis", WINDOW, "--mode", "0", "--sensors", "s1,s2"], "error: --mode 0: must be at least 1"),
    (["coriolis", WINDOW, "--mode", "2", "--sensors", "s1,s2"], "a sensor does not see this mode"),
    # The straight pipe has one sensor (a pair of it is refused), so the sweep asks for the damping.
    (["sweep", EXAMPLE, "--flow", "0:1:3", "--modal-damping"], "has no damping"),
    (["sweep", EXAMPLE, "--flow", "0:1"], "START:STOP:COUNT"),
    (["sweep", EXAMPLE, "--flow", "0:1:2.5"], "whole number"),
    (["sweep", EXAMPLE, "--flow", "0:1:5", "--density", "1:2:3"], "with --density is the one mass flow the sweep runs at"),
    (["sweep", EXAMPLE], "sweep needs --flow or --density"),
    (["sweep", EXAMPLE, "--density", "1:2:3", "--fluid", "oil"], "is not a fluid of the model"),
    (["sweep", EXAMPLE, "--density", "-1:2:3"], "density"),
    (["sweep", EXAMPLE, "--flow", "0:1:3", "--mode", "1"], "go together"),
    (["sweep", EXAMPLE, "--flow", "0:1:3", "--count", "0"], "error: --count 0: must be at least 1"),
    (["coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s2", "--basis", "-1"], "error: --basis -1: must be at least 0"),
])
def test_coriolis_and_sweep_bad_arguments(cmfm, args, expected):
    status, out, err = run(cmfm, *args)
    assert_bad_input(status, out, err, [expected])


def test_sweep_csv_into_a_missing_directory_leaves_nothing(cmfm, tmp_path):
    target = tmp_path / "missing" / "sweep.csv"
    status, out, err = run(cmfm, "sweep", EXAMPLE, "--flow", "0:5:3", "--csv", target)
    assert status == 2 and "could not be written" in err, err
    assert not (tmp_path / "missing").exists()


# ---------------------------------------------------------------------------------------------
# State space, frequency responses, percussion point (issue 5)
# ---------------------------------------------------------------------------------------------

def state_space_from_mat(path):
    import scipy.io
    m = scipy.io.loadmat(path)
    names = lambda key: [str(row[0][0]) for row in m[key]]
    return m["A"], m["B"], m["C"], m["D"], names("input_names"), names("output_names"), m


def independent_frf(a, b, c, d, frequencies):
    """G(i w) = C (i w I - A)^-1 B + D by a dense solve per frequency (numpy), on A balanced by
    LAPACK's gebal (scipy.linalg.matrix_balance): x = [z; z'] makes A's blocks differ by omega^2,
    and an unbalanced solve loses ~8 digits here."""
    import scipy.linalg
    balanced, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    b_bal, c_bal = b / scale[:, None], c * scale[None, :]
    eye = np.eye(a.shape[0])
    return np.array([c_bal @ np.linalg.solve(2j * np.pi * f * eye - balanced, b_bal) + d for f in frequencies])


def test_statespace_mat_read_back_by_scipy_matches_cmfm_frf(cmfm, tmp_path):
    path = tmp_path / "window.mat"
    status, out, err = run(cmfm, "statespace", WINDOW, "--inputs", "M_act,a0", "--outputs", "y_act,y_cor", "-o", path)
    assert status == 0, err
    a, b, c, d, inputs, outputs, m = state_space_from_mat(path)
    assert a.shape == (40, 40) and b.shape == (40, 7) and c.shape == (2, 40) and d.shape == (2, 7)
    assert inputs == ["M_act", "a0.x", "a0.y", "a0.z", "a0.Rx", "a0.Ry", "a0.Rz"] and outputs == ["y_act", "y_cor"]
    # The same keys as the JSON file (docs/state-space-file.md): units in the names.
    assert m["mass_flow_kg_s"][0, 0] == 0 and m["reference_point_m"].ravel().tolist() == [0, 0, 0]
    assert m["modal_frequencies_hz"].ravel()[2] == pytest.approx(86.998742, rel=1e-6)
    frequencies = [10.0, 39.0, 86.0, 87.0, 300.0]
    ours = independent_frf(a, b, c, d, frequencies)
    for j, name in enumerate(["M_act", "a0.Rz"]):
        column = inputs.index(name)
        status, out, err = run(cmfm, "frf", WINDOW, "--in", name, "--out", "y_act", "--f", "10:300:30", "--method", "reduced",
                               "--json")
        assert status == 0, err
        points = {round(p["frequency_hz"], 9): p["reduced"] for p in json.loads(out)["points"]}
        for k, f in enumerate(frequencies):
            if round(f, 9) not in points:
                continue
            value = points[round(f, 9)]
            # 1e-9: both are exact evaluations of the same rational function (cmfm by modal
            # decomposition of A, numpy by LU); Q = 1000 keeps A well conditioned.
            assert complex(value["re"], value["im"]) == pytest.approx(ours[k][0, column], rel=1e-9)


def window_frf(cmfm, tmp_path, extra=(), flow="0"):
    path = tmp_path / f"w{len(list(tmp_path.iterdir()))}.json"
    status, out, err = run(cmfm, "statespace", WINDOW, "--inputs", "a0", "--outputs", "y_act,y_cor", "--flow", flow,
                           "-o", path, *extra)
    assert status == 0, err
    doc = json.loads(path.read_text())
    a, b, c, d = (np.array(doc[k]) for k in "ABCD")
    return doc, a, b, c, d


def test_transmissibility_directions_at_zero_flow(cmfm, tmp_path):
    """Thesis Fig. 2.5, Eq. 2.26: only a_y and alpha_Rx drive y_cor, only alpha_Rz drives y_act."""
    doc, a, b, c, d = window_frf(cmfm, tmp_path)
    g = np.abs(independent_frf(a, b, c, d, np.linspace(5, 600, 120)))
    largest = g.max(axis=0)  # per (output, input)
    big = {(1, 1), (1, 3), (0, 5)}  # (y_cor, a_y), (y_cor, alpha_Rx), (y_act, alpha_Rz)
    top = max(largest[i, j] for i, j in big)
    for i in range(2):
        for j in range(6):
            if (i, j) in big:
                assert largest[i, j] > 1e-3 * top
            else:
                # Issue 5: the other nine below 1e-6 of the largest (the window is symmetric).
                assert largest[i, j] < 1e-6 * top, (doc["output_names"][i], doc["input_names"][j], largest[i, j] / top)


def test_flow_lets_a_y_reach_y_act_in_proportion(cmfm, tmp_path):
    responses = []
    for flow in ("1e-5", "2e-5"):
        doc, a, b, c, d = window_frf(cmfm, tmp_path, flow=flow)
        responses.append(np.abs(independent_frf(a, b, c, d, [39.0, 87.0]))[:, 0, 1])  # y_act <- a_y
    # Linear in Phi to O(Phi^2) (~1e-6 here).
    assert responses[1] == pytest.approx(2 * responses[0], rel=1e-4)
    doc, a, b, c, d = window_frf(cmfm, tmp_path, flow="0")
    at_rest = np.abs(independent_frf(a, b, c, d, [39.0, 87.0]))
    # At rest the coupling is zero by symmetry, to round-off: 1e-7 of the largest transfer
    # function, 1e-5 of the flow-induced one at 1e-5 kg/s.
    assert (at_rest[:, 0, 1] < 1e-4 * responses[0]).all()
    assert (at_rest[:, 0, 1] < 1e-6 * at_rest.max()).all()


def test_static_correction_gives_the_full_static_gain(cmfm, tmp_path):
    gains = {}
    for extra in ((), ("--static-correction",)):
        doc, a, b, c, d = window_frf(cmfm, tmp_path, extra=extra + ("--modes", "6", "--damping", "rayleigh"))
        gains[bool(extra)] = d - c @ np.linalg.solve(a, b)  # G(0)
    status, out, err = run(cmfm, "frf", WINDOW, "--in", "a0.y", "--out", "y_cor", "--f", "0:1:2", "--method", "full",
                           "--json")
    assert status == 0, err
    full = json.loads(out)["points"][0]["full"]["re"]
    # With the correction the static gain is the full model's to round-off (1e-8 asked);
    # without it the 6 modes miss the residual flexibility.
    assert gains[True][1, 1] == pytest.approx(full, rel=1e-8)
    assert abs(gains[False][1, 1] / full - 1) > 1e-6


def test_percussion_point_removes_the_rotation_coupling(cmfm, tmp_path):
    status, out, err = run(cmfm, "percussion", WINDOW, "--mode", "1", "--json")
    assert status == 0, err
    height = json.loads(out)["height_m"]
    assert 0 < height < 0.0935  # between the casing and the top tube
    couplings = {}
    for z in (0.0, height):
        path = tmp_path / f"p{z}.json"
        status, out, err = run(cmfm, "statespace", WINDOW, "--inputs", "a0.y,a0.Rx", "--outputs", "modal", "--reference",
                               f"0,0,{z!r}", "-o", path)
        assert status == 0, err
        b = np.array(json.loads(path.read_text())["B"])
        couplings[z] = b[20, :]  # the first mode's acceleration row (states z1..z20, dz1..dz20)
    assert abs(couplings[0.0][1]) > 1e-3 * abs(couplings[0.0][0])
    # At the percussion point alpha_Rx no longer drives mode 1 (relative to a_y's drive).
    assert abs(couplings[height][1]) < 1e-10 * abs(couplings[height][0])


@pytest.mark.parametrize("args, expected", [
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act", "-o", "model.txt"], "neither a .mat nor a .json"),
    (["statespace", WINDOW, "--inputs", "M_akt", "--outputs", "y_act", "-o", "m.json"], "did you mean 'M_act'"),
    (["statespace", WINDOW, "--inputs", "a0.q", "--outputs", "y_act", "-o", "m.json"], "is not a casing acceleration"),
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act", "--damping", "Q=-1", "-o", "m.json"], "Q=VALUE"),
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act", "--reference", "0,0", "-o", "m.json"], "x,y,z"),
    (["frf", WINDOW, "--in", "a0", "--out", "y_act", "--f", "1:10:3"], "names several inputs"),
    (["frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "1:10"], "START:STOP:COUNT"),
    (["frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "1:10:3", "--method", "exact"], "use reduced, full or both"),
    (["percussion", WINDOW, "--axis", "w"], "is not x, y or z"),
    (["percussion", WINDOW, "--mode", "40"], "not one of the computed modes"),
    (["percussion", WINDOW, "--direction", "0,0,0"], "is zero"),
    (["frf", WINDOW, "--in", "M_act", "--out", "y_act", "--f", "-1:10:3"], "negative frequency"),
    (["frf", WINDOW, "--in", "M_act", "--out", "modal", "--f", "1:10:3", "--method", "full"], "only in a reduced model"),
    (["statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act", "--modes", "0", "-o", "m.json"], "at least 1"),
])
def test_state_space_bad_arguments(cmfm, args, expected, tmp_path):
    status, out, err = run(cmfm, *args, cwd=tmp_path)
    assert_bad_input(status, out, err, [expected])
    assert not list(tmp_path.iterdir())


def test_statespace_into_a_missing_directory_leaves_nothing(cmfm, tmp_path):
    for name in ("m.mat", "m.json"):
        target = tmp_path / "missing" / name
        status, out, err = run(cmfm, "statespace", WINDOW, "--inputs", "M_act", "--outputs", "y_act", "-o", target)
        assert status == 2 and "could not be written" in err, err
    assert not (tmp_path / "missing").exists()


def test_reduced_transmissibility_matches_the_full_model(cmfm, tmp_path):
    """Issue 5: with static correction, the 20-mode model's transmissibilities from a0 to y_cor
    and y_act match the full FRF below the highest retained mode within 1 % of each transfer
    function's largest value; without the correction they are worse."""
    model = tmp_path / "window_damped.yaml"
    # The same window with light stiffness-proportional damping (zeta = beta omega / 2: 1.2e-4 at
    # the swing mode, 8e-3 at the 20th mode), which both the full and the reduced model carry.
    model.write_text(f"cmfm_model: 1\ninclude: [{WINDOW}]\ndamping: {{rayleigh: {{alpha: 0, beta: 1e-6}}}}\n")
    errors = {}
    largest_overall = 0
    for correction in (True, False):
        for output in ("y_cor", "y_act"):
            for axis in ("y", "Rx", "Rz"):
                args = ["frf", model, "--in", f"a0.{axis}", "--out", output, "--f", "1:2000:200", "--method", "both",
                        "--damping", "rayleigh", "--json"] + (["--static-correction"] if correction else [])
                status, out, err = run(cmfm, *args)
                assert status == 0, err
                points = json.loads(out)["points"]
                full = np.array([complex(p["full"]["re"], p["full"]["im"]) for p in points])
                reduced = np.array([complex(p["reduced"]["re"], p["reduced"]["im"]) for p in points])
                largest = np.abs(full).max()
                largest_overall = max(largest_overall, largest)
                # Also the error at 1 Hz relative to |G| there (quasi-static: the residual
                # flexibility the correction adds).
                errors[(correction, output, axis)] = (np.abs(reduced - full).max() / largest, largest,
                                                      abs(reduced[0] / full[0] - 1))
    for (correction, output, axis), (error, largest, _) in errors.items():
        if largest < 1e-6 * largest_overall:
            continue  # zero by symmetry (checked in test_transmissibility_directions_at_zero_flow)
        if correction:
            assert error < 0.01, (output, axis, error)
    seen = [(o, a) for (c, o, a), (e, l, q) in errors.items() if c and l >= 1e-6 * largest_overall]
    print("reduced vs full (max error / max |G| over 1-2000 Hz; relative error at 1 Hz), with / without correction:",
          {f"{o}<-a0.{a}": [f"{errors[(True, o, a)][0]:.1e}", f"{errors[(False, o, a)][0]:.1e}",
                            f"{errors[(True, o, a)][2]:.1e}", f"{errors[(False, o, a)][2]:.1e}"] for o, a in seen})
    # The correction's gain shows at low frequency, where the truncated modes' static part is
    # not small against the response (the peaks, Q ~ 4000, dominate the band-relative error).
    assert all(errors[(True, o, a)][2] < 0.1 * errors[(False, o, a)][2] for o, a in seen)


def test_accelerometer_output_has_the_casing_feedthrough(cmfm, tmp_path):
    """An accelerometer reads g q'' + g0 a0: at low frequency the tube moves with the casing, so
    a0.y -> acc tends to 1 (the feedthrough D), and the reduced model follows the full one."""
    model = tmp_path / "window_accelerometer.yaml"
    model.write_text(f"cmfm_model: 1\ninclude: [{WINDOW}]\ndamping: {{rayleigh: {{alpha: 0, beta: 1e-6}}}}\n"
                     "sensors:\n  acc: {acceleration: window.s1, direction: [0, 1, 0]}\n")
    status, out, err = run(cmfm, "frf", model, "--in", "a0.y", "--out", "acc", "--f", "0.01:300:4", "--damping",
                           "rayleigh", "--json")
    assert status == 0, err
    points = json.loads(out)["points"]
    for p in points:
        full, reduced = complex(p["full"]["re"], p["full"]["im"]), complex(p["reduced"]["re"], p["reduced"]["im"])
        # 20 modes without correction: the truncated modes' mass shows as ~1e-3 above the swing mode.
        assert abs(reduced / full - 1) < 2e-3, p
    # 0.01 Hz: (f / f1)^2 = 6e-8 from rigid.
    assert complex(points[0]["full"]["re"], points[0]["full"]["im"]) == pytest.approx(1, abs=1e-6)
    path = tmp_path / "acc.json"
    status, out, err = run(cmfm, "statespace", model, "--inputs", "a0.y,a0.x", "--outputs", "acc,s1", "-o", path)
    assert status == 0, err
    doc = json.loads(path.read_text())
    assert doc["output_units"] == ["m/s^2", "m"] and doc["input_units"] == ["m/s^2", "m/s^2"]
    d = np.array(doc["D"])
    assert d[1].tolist() == [0, 0]  # a displacement sensor has no feedthrough without correction
    assert abs(d[0, 0]) > 0.1  # the accelerometer's direct reading of a0.y (its rigid part)


def test_coriolis_input_is_the_coriolis_force_of_the_actuation_mode(cmfm, tmp_path):
    directory = tmp_path / "reduced"
    # --correction 0: the 20 undamped modes of statespace's basis (the default adds correction vectors).
    status, out, err = run(cmfm, "coriolis", WINDOW, "--mode", "3", "--sensors", "s1,s2", "--reduced", directory,
                           "--correction", "0")
    assert status == 0, err
    import scipy.io
    c_red = np.asarray(scipy.io.mmread(directory / "C_red.mtx"))
    path = tmp_path / "ss.json"
    status, out, err = run(cmfm, "statespace", WINDOW, "--inputs", "coriolis", "--coriolis-mode", "3", "--outputs",
                           "y_cor", "-o", path)
    assert status == 0, err
    b = np.array(json.loads(path.read_text())["B"])
    # B = [0; -C_red e_3]: the force pattern a unit modal velocity of the twist mode makes per kg/s.
    assert np.allclose(b[20:, 0], -c_red[:, 2], rtol=0, atol=1e-12 * np.abs(c_red).max())
    assert not b[:20].any()

"""Bounded work in the model-file loader (issue 13, section 3): every input ends within 20 s and
3 GiB with exit status 0, 1 or 2, and every documented limit (docs/model-format.md section 17) is
refused at the place that asks for the work.

Run:  python3 -m pytest -q tests/test_hardening_model_bounds.py --cmfm build/apps/cmfm

Every run is made under RLIMIT_AS = 3 GiB and a 20 s timeout: these are the bounds of the issue,
not timing assertions (an allocation past 3 GiB fails instead of swapping, a run past 20 s fails
the test by its timeout).
"""
import json
import re
import resource
import subprocess

import pytest

from cli_support import sanitized

MEMORY_BOUND = 3 << 30  # bytes
TIME_BOUND = 20  # seconds
ERROR_LINE = re.compile(r"^(?P<file>[^\n]*\.yaml):(?P<line>\d+):(?P<column>\d+): error: ", re.M)

# A model of one clamped tube; {path} and {h} are filled in (as in tests/test_cli.py's examples).
HEAD = """cmfm_model: 1
materials:
  steel: {E: 200e9, nu: 0.3, density: 7800}
sections:
  pipe: {outer_diameter: 10e-3, wall: 1e-3}
fluids:
  water: {density: 1000, pressure: 0}
"""


def tube(name, path, h, anchor=""):
    return (f"  {name}: {anchor}\n    section: pipe\n    material: steel\n    fluid: water\n"
            f"    path: {path}\n    max_element_length: {h}\n    ends: {{inlet: fixed, outlet: fixed}}\n")


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BOUND, MEMORY_BOUND))


def run_bounded(cmfm, *args, cwd=None):
    """Runs cmfm within the issue's bounds; returns (status, stdout, stderr) as text. Under
    AddressSanitizer (the CI's second run) the memory bound cannot be set and the time bound is
    tripled: the bounds are the Release build's, which the first run checks."""
    asan = sanitized(cmfm)
    process = subprocess.run([cmfm, *map(str, args)], cwd=cwd, capture_output=True,
                             timeout=TIME_BOUND * (3 if asan else 1), preexec_fn=None if asan else limit_memory)
    return process.returncode, process.stdout.decode("utf-8", "replace"), process.stderr.decode("utf-8", "replace")


def assert_refused_at(result, file_name, line, texts):
    """Exit status 2, nothing on stdout, the first error at FILE:LINE and every text in the message."""
    status, out, err = result
    assert status == 2, f"exit status {status}, expected 2; stderr:\n{err[-2000:]}"
    assert out == ""
    match = ERROR_LINE.search(err)
    assert match, f"no FILE:LINE:COLUMN: error: in\n{err[-2000:]}"
    assert match.group("file").endswith(file_name), err
    assert int(match.group("line")) == line, err
    for text in texts:
        assert text in err, f"'{text}' not in\n{err[-2000:]}"


# ---- includes ------------------------------------------------------------------------------

def write_include_chain(directory, levels):
    """f0.yaml includes f1.yaml ... includes f{levels-1}.yaml; the last defines a clamped beam."""
    for k in range(levels - 1):
        (directory / f"f{k}.yaml").write_text(f"cmfm_model: 1\ninclude: f{k + 1}.yaml\n")
    (directory / f"f{levels - 1}.yaml").write_text(
        HEAD + "nodes:\n  a: [0, 0, 0]\n  b: [1, 0, 0]\n"
        "elements:\n  e: {type: beam, nodes: [a, b], section: pipe, material: steel}\nsupports:\n  a: all\n")
    return directory / "f0.yaml"


def test_include_chain_thousands_deep_is_refused_at_the_include(cmfm, tmp_path):
    # 20 000 levels overflowed the stack before (exit 139 in Release); the limit is 32 levels (the
    # model file is level 1), so the include on line 2 of f31.yaml (the 32nd file) is refused.
    result = run_bounded(cmfm, "check", write_include_chain(tmp_path, 20000))
    assert_refused_at(result, "f31.yaml", 2, ["nests includes more than 32 levels deep", "side by side"])


def test_include_chain_at_the_depth_limit_loads(cmfm, tmp_path):
    status, out, err = run_bounded(cmfm, "check", "--json", write_include_chain(tmp_path, 32))
    assert status == 0, err
    assert json.loads(out)["nodes"] == 2


def test_includes_together_past_the_size_limit_are_refused(cmfm, tmp_path):
    # Five includes of 1023 KiB of comments each: every file is below the 4 MiB limit; the main
    # file and four of them are 4 MiB - 4 KiB + 56 bytes + the main file's 130 bytes, below it;
    # the fifth include (line 7 of main.yaml) goes past it.
    padding = ("# " + "x" * 1021 + "\n") * 1023  # 1023 KiB
    names = []
    for k in range(5):
        (tmp_path / f"part{k}.yaml").write_text("cmfm_model: 1\n" + padding)
        names.append(f"part{k}.yaml")
    (tmp_path / "main.yaml").write_text("cmfm_model: 1\ninclude:\n" + "".join(f"  - {n}\n" for n in names) +
                                        "nodes:\n  a: [0, 0, 0]\n")
    assert_refused_at(run_bounded(cmfm, "check", tmp_path / "main.yaml"), "main.yaml", 7,
                      ["its includes are", "more than the limit of 4194304 bytes"])


def test_model_file_past_the_size_limit_is_refused_before_reading(cmfm, tmp_path):
    path = tmp_path / "big.yaml"
    path.write_bytes(b"cmfm_model: 1\n" + b"#" * (4 << 20))
    assert_refused_at(run_bounded(cmfm, "check", path), "big.yaml", 1, ["more than the limit of 4194304 bytes"])


# ---- parameters ----------------------------------------------------------------------------

def test_ten_thousand_chained_parameters_load_in_linear_time(cmfm, tmp_path):
    # p0 = 1, p_k = p_{k-1} + 1, so p_k = k + 1 exactly (integers, exact in double): the node at
    # [p9999, 0, 0] is at x = 10000. This took 55 s and more (O(n^2)) before; the bound is 20 s.
    count = 10000
    lines = ["cmfm_model: 1", "parameters:", "  p0: 1"]
    lines += [f"  p{k}: p{k - 1}+1" for k in range(1, count)]
    lines += ["nodes:", f"  a: [p{count - 1}, 0, 0]"]
    path = tmp_path / "chain.yaml"
    path.write_text("\n".join(lines) + "\n")
    status, out, err = run_bounded(cmfm, "check", "--json", path)
    assert status == 0, err
    assert json.loads(out)["bounding_box_m"]["max"][0] == float(count)


# ---- elements and YAML aliases -------------------------------------------------------------

def test_forty_aliases_of_a_large_tube_are_refused_at_the_alias(cmfm, tmp_path):
    # Each tube is 1 m of elements of at most 1e-5 m: 100 000 elements. t0 and t1 make 200 000,
    # the limit; t2 (the alias on line 17) would go past it. Before, the forty tubes took GBs.
    text = HEAD + "tubes:\n" + tube("t0", "[[0,0,0],[1,0,0]]", "1e-5", "&big")
    text += "".join(f"  t{k}: *big\n" for k in range(1, 40))
    path = tmp_path / "aliases.yaml"
    path.write_text(text)
    assert text.splitlines()[16] == "  t2: *big"
    assert_refused_at(run_bounded(cmfm, "check", path), "aliases.yaml", 17,
                      ["tube 't2' brings the model to 3e+05 elements, more than the limit of 2e+05",
                       "alias"])


def test_explicit_elements_count_towards_the_element_limit(cmfm, tmp_path):
    # A tube of 1.99999 m in elements of at most 1e-5 m, ceil(199 999) = 199 999 elements, leaves
    # room for one explicit element: the second one (line 22) is refused.
    text = HEAD + "tubes:\n" + tube("t", "[[0,0,0],[1.99999,0,0]]", "1e-5")
    text += ("nodes:\n  a: [0, 1, 0]\n  b: [1, 1, 0]\n  c: [2, 1, 0]\n"
             "elements:\n  e1: {type: beam, nodes: [a, b], section: pipe, material: steel}\n"
             "  e2: {type: beam, nodes: [b, c], section: pipe, material: steel}\n")
    path = tmp_path / "mixed.yaml"
    path.write_text(text)
    assert text.splitlines()[21] == "  e2: {type: beam, nodes: [b, c], section: pipe, material: steel}"
    assert_refused_at(run_bounded(cmfm, "check", path), "mixed.yaml", 22,
                      ["element 'e2' brings the model to 2e+05 elements, more than the limit of 2e+05"])


def test_one_tube_past_the_element_limit_is_refused_at_max_element_length(cmfm, tmp_path):
    # 3 m in steps of 1e-5 m: about 3e5 elements, refused before the path is discretised.
    text = HEAD + "tubes:\n" + tube("t", "[[0,0,0],[3,0,0]]", "1e-5")
    path = tmp_path / "fine.yaml"
    path.write_text(text)
    assert_refused_at(run_bounded(cmfm, "check", path), "fine.yaml", 14,
                      ["tube 't' would have about 3e+05 elements (limit 2e+05)"])


def test_bends_count_towards_the_element_estimate(cmfm, tmp_path):
    # 999 points zig-zagging (997 inner corners) with 10 000 elements per bend ask for about 1e7
    # elements from a few kilobytes: refused before the discretisation. The estimate is the
    # polyline over max_element_length (998 segments of 0.1 sqrt(2) m over 0.01 m) plus the bends.
    points = ",".join(f"[{k * 0.1},{0.1 * (k % 2)},0]" for k in range(999))
    estimate = 998 * 0.1 * 2**0.5 / 0.01 + 997 * 10000
    text = HEAD + "tubes:\n" + tube("t", f"[{points}]", "0.01") + "    bend_radius: 0.01\n    elements_per_bend: 10000\n"
    path = tmp_path / "bends.yaml"
    path.write_text(text)
    assert_refused_at(run_bounded(cmfm, "check", path), "bends.yaml", 14, [f"would have about {estimate:.3g} elements"])


def test_path_with_more_than_a_thousand_points_is_refused_at_the_path(cmfm, tmp_path):
    points = ",".join(f"[{k * 0.1},{0.05 * (k % 2)},0]" for k in range(1001))
    path = tmp_path / "points.yaml"
    path.write_text(HEAD + "tubes:\n" + tube("t", f"[{points}]", "0.1"))
    assert_refused_at(run_bounded(cmfm, "check", path), "points.yaml", 13,
                      ["path has 1001 points, more than the limit of 1000"])


def test_path_with_a_thousand_points_loads(cmfm, tmp_path):
    # The limit itself is accepted: a zig-zag of 1000 points, every segment one element.
    points = ",".join(f"[{k * 0.1},{0.05 * (k % 2)},0]" for k in range(1000))
    path = tmp_path / "points.yaml"
    path.write_text(HEAD + "tubes:\n" + tube("t", f"[{points}]", "0.2"))
    status, out, err = run_bounded(cmfm, "check", "--json", path)
    assert status == 0, err
    assert json.loads(out)["tube_elements"] == 999


def test_tube_with_more_than_a_thousand_named_points_is_refused_at_points(cmfm, tmp_path):
    # 1001 'at' points, each searched among all nodes of the tube: refused before the search.
    named = "".join(f"      p{k}: {{at: [{k * 1e-3}, 0, 0]}}\n" for k in range(1001))
    path = tmp_path / "named.yaml"
    path.write_text(HEAD + "tubes:\n" + tube("t", "[[0,0,0],[1,0,0]]", "1e-3") + "    points:\n" + named)
    assert_refused_at(run_bounded(cmfm, "check", path), "named.yaml", 17,
                      ["tube 't' has 1001 named points, more than the limit of 1000"])


def test_nested_aliases_are_refused_at_the_alias(cmfm, tmp_path):
    # "Billion laughs": each level repeats the one before ten times. A level-k list has
    # n_k = 1 + 10 n_(k-1) = (10^(k+2) - 1) / 9 nodes (n_0 = 11), so the aliases of level k bring
    # in 10 n_(k-1): 110, 1110, 11110 by level 3 (12 330), and level 4 (line 7) adds 111 110, past
    # 1e5; level 9 would be about 10^11 visits.
    lines = ["cmfm_model: 1", "nodes: {a: [0, 0, 0]}", "l0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * 10) + "]" for k in range(1, 10)]
    path = tmp_path / "laughs.yaml"
    path.write_text("\n".join(lines) + "\n")
    assert_refused_at(run_bounded(cmfm, "check", path), "laughs.yaml", 7,
                      ["YAML aliases (*name) up to here repeat more than 1e+05 YAML nodes"])


def test_a_few_aliases_load(cmfm, tmp_path):
    # Sharing a small mapping is what aliases are for: the second tube is a whole alias of the
    # first (the same path, each clamped at its own ends). Two tubes of 10 elements each.
    text = HEAD + "tubes:\n" + tube("t0", "[[0,0,0],[1,0,0]]", "0.1", "&one") + "  t1: *one\n"
    path = tmp_path / "two.yaml"
    path.write_text(text)
    status, out, err = run_bounded(cmfm, "check", "--json", path)
    assert status == 0, err
    assert json.loads(out)["tube_elements"] == 20


@pytest.mark.parametrize("text, line", [
    ("nodes: &a {n: *a}\n", 2),
    ("supports: &a {n: [*a]}\nnodes: {n: [0, 0, 0]}\n", 2),
])
def test_alias_cycle_is_refused(cmfm, tmp_path, text, line):
    path = tmp_path / "cycle.yaml"
    path.write_text("cmfm_model: 1\n" + text)
    assert_refused_at(run_bounded(cmfm, "check", path), "cycle.yaml", line,
                      ["refers to the node that contains it (a cycle)"])


def test_dense_yaml_below_the_size_limit_ends_within_bounds(cmfm, tmp_path):
    # The densest YAML (two bytes a node) under an unknown key: yaml-cpp builds the whole tree
    # before the schema is checked. 1 MiB here (a quarter of the limit, to keep the test short);
    # the limit itself was measured (docs/model-format.md section 17).
    path = tmp_path / "dense.yaml"
    path.write_text("cmfm_model: 1\nx: [" + ",".join(["0"] * (1 << 19)) + "]\n")
    assert_refused_at(run_bounded(cmfm, "check", path), "dense.yaml", 2, ["unknown key 'x'"])

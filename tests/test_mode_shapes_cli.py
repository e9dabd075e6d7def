"""Mode shapes and modes chosen by what they are (issue 15): `cmfm shapes --vtu` read back with an
independent reader (meshio), `cmfm modes` labels and participations, `--mode drive` and
`--mode near:HZ` in coriolis, sweep and percussion, a crossing of the drive mode, and every
rejection of a bad choice.

Run:  python -m pytest -q tests/test_mode_shapes_cli.py --cmfm build/apps/cmfm
"""
import json
import math
import pathlib
import xml.etree.ElementTree as ElementTree

import meshio
import numpy as np
import pytest
import yaml

from cli_support import run, sanitized

HERE = pathlib.Path(__file__).resolve().parent
EXAMPLES = HERE.parent / "examples"
WINDOW = EXAMPLES / "window_cmfm.yaml"
TWO_DOF = EXAMPLES / "two_dof.yaml"

# The window's geometry as its file gives it (independent of cmfm's discretisation).
PARAMETERS = yaml.safe_load(WINDOW.read_text())["parameters"]
W, H, R, D = (float(PARAMETERS[key]) for key in ("W", "H", "R", "D"))


def on_window_centre_line(point):
    """Whether a point lies on the window's path: the legs x = -+W/2 up to z = H - R, the top z = H
    between the bends, the bends of radius R about (-+(W/2 - R), H - R), all in y = 0."""
    x, y, z = point
    if abs(y) > 1e-12:
        return False
    if abs(abs(x) - W / 2) < 1e-12 and -1e-12 <= z <= H - R + 1e-12:
        return True
    if abs(z - H) < 1e-12 and abs(x) <= W / 2 - R + 1e-12:
        return True
    centre = (math.copysign(W / 2 - R, x), H - R)
    # The polygonal bend's nodes lie on the arc (to round-off of the path's trigonometry).
    return abs(math.hypot(x - centre[0], z - centre[1]) - R) < 1e-12 and abs(x) >= W / 2 - R - 1e-12 \
        and z >= H - R - 1e-12


def shapes(cmfm, tmp_path, *args):
    directory = tmp_path / "shapes"
    status, out, err = run(cmfm, "shapes", WINDOW, "--vtu", directory, "--json", *args)
    assert status == 0, err
    return directory, json.loads(out)


def test_window_shapes_read_back_with_meshio(cmfm, tmp_path):
    directory, document = shapes(cmfm, tmp_path)
    labels = [shape["label"] for shape in document["shapes"]]
    assert labels[:3] == ["Coriolis for drive, out-of-plane swing", "in-plane, antisymmetric",
                          "drive, out-of-plane twist"]
    mesh = meshio.read(directory / "mode_1.vtu")
    node = mesh.point_data["node"]
    displacement = mesh.point_data["displacement"]
    rotation = mesh.point_data["rotation"]
    centre = np.arange(len(node)) == node  # the first points are the nodes themselves
    nodes = np.flatnonzero(centre)
    assert len(nodes) > 100
    # Every node is on the window's centre line, or one of the four casing nodes beside the
    # transducers (at z = H, x = -+r_act, -+r_s).
    casing = [(3 * W / 8, 0, H), (-3 * W / 8, 0, H), (W / 4, 0, H), (-W / 4, 0, H)]
    for p in mesh.points[nodes]:
        assert on_window_centre_line(p) or any(np.allclose(p, c, atol=1e-15) for c in casing), p
    # Both feet and the middle of the top tube are nodes.
    for expected in [(-W / 2, 0, 0), (W / 2, 0, 0)]:
        assert np.min(np.linalg.norm(mesh.points[nodes] - expected, axis=1)) < 1e-15
    # The swing moves out of the plane (y) only: x and z to round-off on the centre line.
    largest = np.abs(displacement[nodes, 1]).max()
    assert largest > 0
    assert np.abs(displacement[nodes][:, [0, 2]]).max() < 1e-12 * largest
    # The largest node translation is a tenth of the model's size (docs/mode-shapes.md).
    size = np.linalg.norm(np.ptp(mesh.points[nodes], axis=0))
    assert np.linalg.norm(displacement[nodes], axis=1).max() == pytest.approx(0.1 * size, rel=1e-12)
    # Surface points: within the tube radius times the rotation of their node's displacement.
    surface = np.flatnonzero(~centre)
    assert len(surface) > 0
    offsets = np.linalg.norm(mesh.points[surface] - mesh.points[node[surface]], axis=1)
    assert np.allclose(offsets, D / 2, rtol=1e-12)
    difference = np.linalg.norm(displacement[surface] - displacement[node[surface]], axis=1)
    bound = D / 2 * np.linalg.norm(rotation[node[surface]], axis=1)
    assert np.all(difference <= bound * (1 + 1e-9) + 1e-18)
    assert difference.max() > 0  # the rotation is there
    # Cells: a line per tube element, quadrilaterals of the surface.
    assert mesh.cells_dict["line"].shape[1] == 2 and mesh.cells_dict["quad"].shape[1] == 4
    # The twist (mode 3) is antisymmetric about x = 0: u_y(x) = -u_y(-x) on the centre line.
    twist = meshio.read(directory / "mode_3.vtu")
    # The tube's nodes: the casing nodes beside the transducers share their positions (at rest).
    tube = [i for i in nodes
            if not (any(np.allclose(mesh.points[i], c, atol=1e-15) for c in casing)
                    and not twist.point_data["displacement"][i].any())]
    points, u = twist.points[tube], twist.point_data["displacement"][tube]
    for p, value in zip(points, u):
        mirror = np.argmin(np.linalg.norm(points - p * [-1, 1, 1], axis=1))
        # Exact by symmetry; the eigensolver's vectors (Ritz tolerance 1e-10) carry 3e-9 of
        # asymmetry, so 1e-7 of the largest displacement.
        assert value[1] == pytest.approx(-u[mirror][1], abs=1e-7 * np.abs(u[:, 1]).max())
    # The collection lists the six modes in order, and modes.json the same labels.
    collection = ElementTree.parse(directory / "modes.pvd").getroot()
    files = [d.get("file") for d in collection.iter("DataSet")]
    assert files == [f"mode_{i}.vtu" for i in range(1, 7)]
    listing = json.loads((directory / "modes.json").read_text())
    assert [s["label"] for s in listing["shapes"]] == labels
    assert (directory / ".cmfm-manifest").exists()


def test_coriolis_shapes_at_flow_are_complex(cmfm, tmp_path):
    directory, document = shapes(cmfm, tmp_path, "--modes", "drive,1", "--flow", "1e-3")
    assert [s["file"] for s in document["shapes"]] == ["Coriolis_mode_3.vtu", "Coriolis_mode_1.vtu"]
    mesh = meshio.read(directory / "Coriolis_mode_3.vtu")
    real, imaginary = mesh.point_data["displacement_real"], mesh.point_data["displacement_imaginary"]
    # Phase 0 is the real part; the Coriolis force adds an imaginary swing to the twist.
    assert np.array_equal(mesh.point_data["displacement"], real)
    assert 0 < np.abs(imaginary).max() < np.abs(real).max()
    # At --phase 90 the displacement is Re(u e^(i pi/2)) = -Im u.
    directory90 = tmp_path / "phase"
    status, out, err = run(cmfm, "shapes", WINDOW, "--vtu", directory90, "--modes", "drive", "--flow", "1e-3",
                           "--phase", "90")
    assert status == 0, err
    turned = meshio.read(directory90 / "Coriolis_mode_3.vtu").point_data["displacement"]
    assert np.allclose(turned, -imaginary, atol=1e-12 * np.abs(real).max())


def test_modes_json_has_labels_and_participations(cmfm):
    status, out, err = run(cmfm, "modes", WINDOW, "--count", "3", "--json")
    assert status == 0, err
    document = json.loads(out)
    assert document["drive"] == "M_act"
    assert {"mirror": "x = 0", "contains_all_nodes": False} in document["symmetry"]
    twist = document["modes"][2]
    assert twist["label"] == "drive, out-of-plane twist"
    assert twist["input_participation"]["M_act"] == 1.0
    assert twist["output_observation"]["y_act"] == 1.0
    assert twist["output_observation"]["y_cor"] < 1e-6
    swing = document["modes"][0]
    assert swing["output_observation"]["y_cor"] == 1.0 and swing["out_of_plane_share"] > 1 - 1e-12


def coriolis(cmfm, *args):
    status, out, err = run(cmfm, "coriolis", *args, "--json")
    assert status == 0, err
    return json.loads(out), err


def test_mode_drive_and_near_choose_the_twist(cmfm):
    by_index, _ = coriolis(cmfm, WINDOW, "--mode", "3", "--sensors", "s1,s2", "--flow", "1e-3")
    for choice in ("drive", "near:87"):
        chosen, err = coriolis(cmfm, WINDOW, "--mode", choice, "--sensors", "s1,s2", "--flow", "1e-3")
        assert err == ""
        assert chosen["mode"] == 3
        assert chosen["time_lag_s"] == by_index["time_lag_s"]
        assert chosen["mode_choice"]["label"] == "drive, out-of-plane twist"
    status, out, err = run(cmfm, "coriolis", WINDOW, "--mode", "drive", "--sensors", "s1,s2")
    assert status == 0 and "mode 3: the drive mode" in out and "out-of-plane twist" in out


def test_drive_follows_the_twist_through_a_crossing(cmfm):
    """A wide window (W = 0.3 m) puts an in-plane mode below the twist: --mode 3 is that mode (the
    sensors barely see it), --mode drive is the twist at index 4, with the time lag of --mode 4."""
    wide = ("--set", "W=0.3")
    status, out, err = run(cmfm, "coriolis", WINDOW, *wide, "--mode", "3", "--sensors", "s1,s2", "--flow", "1e-3")
    assert status != 0 or "barely seen" in err
    assert "barely seen by s1, s2" in err
    drive, err = coriolis(cmfm, WINDOW, *wide, "--mode", "drive", "--sensors", "s1,s2", "--flow", "1e-3")
    assert drive["mode"] == 4 and drive["mode_choice"]["label"] == "drive, out-of-plane twist"
    fourth, _ = coriolis(cmfm, WINDOW, *wide, "--mode", "4", "--sensors", "s1,s2", "--flow", "1e-3")
    assert drive["time_lag_s"] == fourth["time_lag_s"]
    # With --strict the barely-seen choice is refused, naming the option.
    status, out, err = run(cmfm, "coriolis", WINDOW, *wide, "--mode", "3", "--sensors", "s1,s2", "--strict")
    assert status == 2 and err.startswith("error: --mode 3: mode 3 is barely seen"), err


def test_sweep_and_percussion_take_a_mode_choice(cmfm):
    status, out, err = run(cmfm, "sweep", WINDOW, "--flow", "0:1e-3:3", "--mode", "drive", "--sensors", "s1,s2",
                           "--json")
    assert status == 0, err
    by_index = run(cmfm, "sweep", WINDOW, "--flow", "0:1e-3:3", "--mode", "3", "--sensors", "s1,s2", "--json")
    assert json.loads(out)["steps"] == json.loads(by_index[1])["steps"]
    status, out, err = run(cmfm, "percussion", WINDOW, "--mode", "near:40", "--json")
    assert status == 0, err
    assert json.loads(out)["mode"] == 1
    # The in-plane mode is not excited by casing rotations about x at all: no point is invented.
    status, out, err = run(cmfm, "percussion", WINDOW, "--mode", "2")
    assert status == 2 and "is not excited by casing rotations about x at all" in err, err


@pytest.mark.parametrize("args, message", [
    (["coriolis", TWO_DOF, "--mode", "drive", "--sensors", "s1,s2"], "the model names no drive"),
    (["coriolis", WINDOW, "--mode", "near:abc", "--sensors", "s1,s2"], "is not near:HZ"),
    (["coriolis", WINDOW, "--mode", "dirve", "--sensors", "s1,s2"], "is not a whole number, drive or near:HZ"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--modes", "1,1"], "names '1' twice"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--modes", "3,drive"], "which the list already has"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--modes", "0"], "--modes 0"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--modes", "1,,2"], "empty item"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--ring-points", "2"], "--ring-points 2"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--modes", "1000"], "--modes 1000"),
    (["shapes", WINDOW, "--vtu", "{tmp}/file"], "--vtu"),
    (["shapes", WINDOW], "neither is given"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--gif"], "--gif: needs --png"),
    (["shapes", WINDOW, "--vtu", "{tmp}/v", "--png", "{tmp}/v"], "is also the --png directory"),
])
def test_bad_choices_are_refused_naming_the_option(cmfm, tmp_path, args, message):
    (tmp_path / "file").write_text("not a directory\n")
    args = [str(a).replace("{tmp}", str(tmp_path)) for a in args]
    status, out, err = run(cmfm, *args)
    assert status == 2, err
    assert message in err, err
    assert not (tmp_path / "v").exists()


def test_model_file_drive_is_checked(cmfm, tmp_path):
    text = WINDOW.read_text().replace("drive: M_act", "drive: M_akt")
    path = tmp_path / "window.yaml"
    path.write_text(text)
    status, out, err = run(cmfm, "check", path)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("drive:"))
    assert status == 2 and err.startswith(f"{path}:{line}:8: error: drive 'M_akt' is not an actuator or input"), err
    assert "did you mean 'M_act'?" in err


DUAL = EXAMPLES / "dual_u_tube.yaml"


def read_matrix(path):
    import scipy.io
    import scipy.sparse
    return scipy.sparse.csc_matrix(scipy.io.mmread(str(path)))


def test_dual_tube_drive_mode_and_time_lag_against_an_independent_solve(cmfm, tmp_path):
    """examples/dual_u_tube.yaml: --mode drive is the antiphase swing, and its Coriolis time lag
    agrees with a solve of the quadratic eigenproblem that shares nothing with cmfm's but the
    exported matrices: SciPy's sparse LU in a Rayleigh-functional inverse iteration from the
    undamped mode (scipy eigsh) that the drive force pair excites most, the drive and pick-off rows
    built here from nodes.csv, named_points.csv and dofs.csv."""
    import scipy.sparse.linalg
    flow = 0.1
    status, out, err = run(cmfm, "modes", DUAL, "--count", "6", "--json")
    assert status == 0, err
    labels = [m["label"] for m in json.loads(out)["modes"]]
    assert labels[:2] == ["in-phase out-of-plane swing", "drive, antiphase out-of-plane swing"]
    assert labels[5] == "Coriolis for drive, antiphase out-of-plane twist"
    cmfm_result, err = coriolis(cmfm, DUAL, "--mode", "drive", "--sensors", "pick_in,pick_out", "--flow", flow)
    assert cmfm_result["mode"] == 2 and err == ""

    directory = tmp_path / "export"
    status, out, err = run(cmfm, "export", DUAL, "--matrices", directory)
    assert status == 0, err
    M, K, C1, D, N2 = (read_matrix(directory / f"{name}.mtx") for name in ("M", "K", "C1", "D", "N2"))
    dof = {}
    for line in (directory / "dofs.csv").read_text().splitlines()[1:]:
        index, node, direction = line.split(",")
        dof[(node, direction)] = int(index)
    points = {}
    for line in (directory / "named_points.csv").read_text().splitlines()[1:]:
        name, _, node = line.split(",")
        points[name] = node
    nodes = {line.split(",")[1]: [float(v) for v in line.split(",")[2:5]]
             for line in (directory / "nodes.csv").read_text().splitlines()[1:]}
    # The apex is where the file puts it: x = 0, z = H on each tube plane y = +-g.
    assert nodes[points["tube_a.apex"]] == pytest.approx([0, 0.015, 0.15], abs=1e-15)
    n = M.shape[0]

    def row(first, second):
        g = np.zeros(n)
        g[dof[(points[first], "uy")]] += 1
        g[dof[(points[second], "uy")]] -= 1
        return g

    drive = row("tube_a.apex", "tube_b.apex")
    pick_in, pick_out = row("tube_a.pick_in", "tube_b.pick_in"), row("tube_a.pick_out", "tube_b.pick_out")
    # The export's own transducer matrices (B.mtx, C.mtx, named in model.json) are these rows.
    import scipy.io
    description = json.loads((directory / "model.json").read_text())
    column = {entry["name"]: entry["column"] for entry in description["inputs"]}
    line = {entry["name"]: entry["row"] for entry in description["outputs"]}
    B, C = scipy.io.mmread(str(directory / "B.mtx")), scipy.io.mmread(str(directory / "C.mtx"))
    assert np.array_equal(B[:, column["drive"]], drive)
    assert np.array_equal(C[line["pick_in"]], pick_in) and np.array_equal(C[line["pick_out"]], pick_out)
    assert description["damping"]["modal"]["zeta"] == 1 / (2 * 1000)  # Q = 1000 in the file
    assert description["operating_point"] == {"mass_flow_kg_s": 0, "pressure_pa": 0}
    types = {l.split(",")[2] for l in (directory / "elements.csv").read_text().splitlines()[1:]}
    assert types == {"tube"}
    # Undamped modes at rest near 130 Hz (cmfm chooses at zero flow); the drive mode is the one
    # with the largest (phi^T b)^2 / omega^2.
    values, vectors = scipy.sparse.linalg.eigsh(K.tocsc(), k=4, M=M, sigma=(2 * np.pi * 130) ** 2)
    stiffness = (K + flow**2 * N2).tocsc()
    compliance = (vectors.T @ drive) ** 2 / values
    best = int(np.argmax(compliance))
    assert np.sqrt(values[best]) / (2 * np.pi) == pytest.approx(cmfm_result["mode_choice"]["undamped_frequency_hz"],
                                                                rel=1e-9)
    # (s^2 M + s (D + Phi C1) + K + Phi^2 N2) v = 0 by inverse iteration with the Rayleigh
    # functional v^H Q(s) v = 0 as the shift: it converges to the eigenpair nearest the start.
    damping = (D + flow * C1).tocsc()
    v = vectors[:, best].astype(complex)
    s = 1j * np.sqrt(values[best])
    for _ in range(40):
        Q = (s * s * M + s * damping + stiffness).tocsc()
        w = scipy.sparse.linalg.splu(Q).solve((2 * s * M + damping) @ v)
        v = w / np.linalg.norm(w)
        a, b, c = np.vdot(v, M @ v), np.vdot(v, damping @ v), np.vdot(v, stiffness @ v)
        roots = np.roots([a, b, c])
        new = roots[np.argmin(np.abs(roots - s))]
        # The Rayleigh functional of the round-off-limited vector scatters by ~1e-11 relative
        # (K's entries span 9 orders): 1e-9 is converged, far below the 1e-6 compared.
        converged = abs(new - s) < 1e-9 * abs(s)
        s = new
        if converged:
            break
    assert converged
    # The residual against the size of its terms: round-off of K (stiff manifold beside thin
    # tubes, entries over 9 orders) leaves ~1e-9 of it.
    residual = np.linalg.norm((s * s * M + s * damping + stiffness) @ v)
    scale = np.linalg.norm(stiffness @ v) + abs(s) * np.linalg.norm(damping @ v) + abs(s) ** 2 * np.linalg.norm(M @ v)
    assert residual < 1e-8 * scale
    phase = np.angle((pick_in @ v) / (pick_out @ v))
    time_lag = phase / s.imag
    # The default projection (20 modes + correction vectors) claims the time lag of the full
    # problem to 1e-6 (issue 13); the frequency to 1e-9.
    assert cmfm_result["frequency_hz"] == pytest.approx(s.imag / (2 * np.pi), rel=1e-9)
    assert cmfm_result["time_lag_s"] == pytest.approx(time_lag, rel=1e-6)
    assert abs(time_lag) > 1e-6  # 10 us at 0.1 kg/s: the flow is felt


def test_dual_tube_near_choice_between_in_phase_and_antiphase_is_ambiguous(cmfm):
    """The in-phase swing (134.13 Hz) and the antiphase drive mode (135.49 Hz) lie within 1 %:
    near:134.8 says so, and --strict refuses it; drive is not ambiguous."""
    status, out, err = run(cmfm, "coriolis", DUAL, "--mode", "near:134.8", "--sensors", "pick_in,pick_out")
    assert "ambiguous" in err
    status, out, err = run(cmfm, "coriolis", DUAL, "--mode", "near:134.8", "--sensors", "pick_in,pick_out", "--strict")
    assert status == 2 and "ambiguous" in err
    status, out, err = run(cmfm, "coriolis", DUAL, "--mode", "drive", "--sensors", "pick_in,pick_out", "--strict")
    assert status == 0, err


def test_pictures_and_animation_without_a_shell(cmfm, tmp_path):
    """--png draws a picture per mode and --gif one period of it (24 frames), through the Python
    script started without a shell: a folder name with $(...) and a quote is a name."""
    from PIL import Image
    directory = tmp_path / 'p$(touch pwned)"q'
    status, out, err = run(cmfm, "shapes", WINDOW, "--modes", "drive", "--flow", "1e-3", "--png", directory, "--gif",
                           cwd=tmp_path)
    assert status == 0, err
    assert not (tmp_path / "pwned").exists()
    picture, animation = directory / "Coriolis_mode_3.png", directory / "Coriolis_mode_3.gif"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(animation) as gif:
        assert gif.format == "GIF" and gif.n_frames == 24
    assert sorted(p.name for p in directory.iterdir()) == [".cmfm-manifest", animation.name, picture.name]


@pytest.mark.parametrize("model", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.name)
def test_the_docs_have_the_pictures_of_every_example(cmfm, tmp_path, model):
    """docs/pictures/NAME/ is what scripts/example_pictures.sh makes with `cmfm shapes --png`: the
    same files (the pictures themselves depend on the matplotlib version, their names do not)."""
    if sanitized(cmfm):
        pytest.skip("the time here is matplotlib's, not cmfm's: the Release run checks the pictures")
    committed = HERE.parent / "docs" / "pictures" / model.stem
    status, out, err = run(cmfm, "shapes", model, "--png", tmp_path / "p")
    assert status == 0, err
    made = sorted(p.name for p in (tmp_path / "p").iterdir())
    assert sorted(p.name for p in committed.iterdir()) == made
    assert any(name.endswith(".png") for name in made)


def test_sweep_table_shows_the_followed_phase_and_a_density_sweep_its_flow(cmfm):
    status, out, err = run(cmfm, "sweep", WINDOW, "--flow", "0:1e-3:3", "--mode", "drive", "--sensors", "s1,s2")
    assert status == 0, err
    assert "followed: mode 3 (the drive mode" in out and "dt3 [s]" in out
    document = json.loads(run(cmfm, "sweep", WINDOW, "--flow", "0:1e-3:3", "--mode", "drive", "--sensors", "s1,s2",
                              "--json")[1])
    last = [line for line in out.splitlines() if line.strip().startswith("3 ")][0]
    assert float(last.split()[-1]) == pytest.approx(document["steps"][2]["time_lag_s"], rel=1e-9)
    assert document["mode_choice"]["label"] == "drive, out-of-plane twist"
    # A density sweep runs at --flow (here 1e-3 kg/s instead of the file's 0) and says so.
    status, out, err = run(cmfm, "sweep", WINDOW, "--density", "1.2:998:3", "--flow", "1e-3", "--mode", "3",
                           "--sensors", "s1,s2", "--json")
    assert status == 0, err
    document = json.loads(out)
    assert document["mass_flow_kg_s"] == 1e-3
    assert all(step["time_lag_s"] != 0 for step in document["steps"])
    status, out, err = run(cmfm, "sweep", WINDOW, "--density", "1.2:998:3", "--flow", "1e-3")
    assert status == 0 and "over fluid density at mass flow 0.001 kg/s" in out, err

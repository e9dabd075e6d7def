#!/usr/bin/env python3
"""Draws mode shapes in 3D with matplotlib (Agg backend): `cmfm shapes --png DIR [--gif]`.

Usage:  python3 scripts/plot_shapes.py SPEC.json

`cmfm shapes` writes the spec into the output folder and runs this script on it; the pictures go
beside the spec. Spec (JSON object):
    {
      "model":  "examples/window_cmfm.yaml",   the model file (for the figure's note)
      "nodes":  [[x, y, z], ...],              every node at rest [m]
      "lines":  [[i, j], ...],                 the elements as node pairs (beams, tubes, trusses,
                                               bushings, rigid links)
      "marks":  [{"kind": "actuator" | "sensor" | "point", "name": ..., "position": [x, y, z]}],
      "gif":    false,                         also FILE.gif: one period of the motion, 24 frames
      "shapes": [{"file": "mode_1",            writes FILE.png (80 dpi)
                  "title": "mode 1: 39.7 Hz, out-of-plane swing",
                  "complex": false,
                  "displacement_real": [[ux, uy, uz], ...],       per node, scaled by cmfm
                  "displacement_imaginary": [[...], ...]}]}      (zero for an undamped mode)
The displacement is drawn as it is (cmfm scales the largest to a tenth of the model's size). A
picture shows the model at rest (grey) and deformed at phase 0 (blue), with the actuators (red
triangles), sensors (green squares) and named points (black dots, labelled); a complex (Coriolis)
mode also shows the shape a quarter period later (orange, dashed), and its animation is the
travelling shape Re(u e^(i phi)) over a period.

Each output is written to a temporary file in the folder and renamed onto its name. Exit status 0,
or 1 with a message naming the spec for a bad spec.
"""
import json
import math
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

MARK_STYLE = {"actuator": ("^", "tab:red"), "sensor": ("s", "tab:green"), "point": ("o", "black")}


def fail(spec_path, message):
    print(f"{spec_path}: error: {message}", file=sys.stderr)
    sys.exit(1)


def segments(points, lines):
    """The lines as one polyline array with NaN breaks (one plot call for thousands of elements)."""
    out = np.full((3 * len(lines), 3), np.nan)
    for k, (i, j) in enumerate(lines):
        out[3 * k] = points[i]
        out[3 * k + 1] = points[j]
    return out


def axes_for(figure, nodes, displacement):
    axes = figure.add_subplot(projection="3d")
    reach = np.vstack([nodes, nodes + displacement, nodes - displacement])
    low, high = reach.min(axis=0), reach.max(axis=0)
    span = np.maximum(high - low, 1e-3 * max(high - low))
    centre = (low + high) / 2
    for setter, c, s in zip((axes.set_xlim, axes.set_ylim, axes.set_zlim), centre, span):
        setter(c - 0.55 * s, c + 0.55 * s)
    axes.set_box_aspect(span)  # equal scales: a tube looks like a tube
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_zlabel("z (m)")
    axes.locator_params(nbins=4)
    return axes


def draw_marks(axes, marks):
    for mark in marks:
        marker, colour = MARK_STYLE[mark["kind"]]
        x, y, z = mark["position"]
        axes.scatter([x], [y], [z], marker=marker, color=colour, s=30 if mark["kind"] != "point" else 8,
                     depthshade=False)
        if mark["kind"] != "point":
            axes.text(x, y, z, " " + mark["name"], color=colour, fontsize=7)


def replace_atomically(path, write):
    folder = os.path.dirname(path) or "."
    # The temporary keeps the extension: the writers choose the format by it.
    handle, temporary = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".",
                                         suffix=".partial" + os.path.splitext(path)[1])
    os.close(handle)
    try:
        write(temporary)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp's 0600 is for the temporary only
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def main():
    if len(sys.argv) != 2:
        print("usage: plot_shapes.py SPEC.json", file=sys.stderr)
        sys.exit(2)
    spec_path = sys.argv[1]
    with open(spec_path, encoding="utf-8") as f:
        spec = json.load(f)
    for key in ("nodes", "lines", "marks", "shapes"):
        if key not in spec:
            fail(spec_path, f"the key '{key}' is missing")
    nodes = np.array(spec["nodes"], dtype=float).reshape(-1, 3)
    lines = [tuple(pair) for pair in spec["lines"]]
    if any(not (0 <= i < len(nodes) and 0 <= j < len(nodes)) for i, j in lines):
        fail(spec_path, "a line names a node that is not in 'nodes'")
    folder = os.path.dirname(os.path.abspath(spec_path))
    rest = segments(nodes, lines)
    for shape in spec["shapes"]:
        real = np.array(shape["displacement_real"], dtype=float).reshape(-1, 3)
        imaginary = np.array(shape["displacement_imaginary"], dtype=float).reshape(-1, 3)
        if real.shape != nodes.shape or imaginary.shape != nodes.shape:
            fail(spec_path, f"{shape['file']}: the displacement has {len(real)} rows, the model {len(nodes)} nodes")
        amplitude = np.sqrt(real ** 2 + imaginary ** 2)
        figure = plt.figure(figsize=(6.4, 5.2))
        axes = axes_for(figure, nodes, amplitude)
        axes.plot(*rest.T, color="0.6", linewidth=1.0, label="at rest")
        (deformed,) = axes.plot(*segments(nodes + real, lines).T, color="tab:blue", linewidth=1.6,
                                label="phase 0" if shape["complex"] else "mode shape")
        if shape["complex"]:
            # Re(u e^(i phi)) at phi = -pi/2 is Im u: the shape a quarter period earlier.
            axes.plot(*segments(nodes + imaginary, lines).T, color="tab:orange", linewidth=1.2, linestyle="--",
                      label="a quarter period earlier")
        draw_marks(axes, spec["marks"])
        axes.set_title(shape["title"], fontsize=10)
        axes.legend(loc="upper left", fontsize=7)
        output = os.path.join(folder, shape["file"] + ".png")
        replace_atomically(output, lambda path: figure.savefig(path, dpi=80, format="png"))
        if spec.get("gif"):
            def frame(k):
                phase = 2 * math.pi * k / 24
                deformed.set_data_3d(*segments(nodes + real * math.cos(phase) - imaginary * math.sin(phase), lines).T)
                return (deformed,)
            animation = FuncAnimation(figure, frame, frames=24, blit=False)
            replace_atomically(os.path.join(folder, shape["file"] + ".gif"),
                               lambda path: animation.save(path, writer=PillowWriter(fps=12), dpi=80))
        plt.close(figure)


if __name__ == "__main__":
    main()

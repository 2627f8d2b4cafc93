#!/usr/bin/python3
"""Draws mechanism.png from mechanism.csv (written by suffusion-fe): the magnitude of the motion of
the failure mechanism over the mesh, with arrows for its direction.

Usage: plot_mechanism.py MECHANISM.csv OUT.png
The CSV's first line is '# title'; then cell,x,y,ux,uy, four rows per cell, counter-clockwise.
"""
import sys
import textwrap

import figure_files
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
import numpy as np  # noqa: E402


def main(csv_path, png_path):
    with open(csv_path) as handle:
        title = handle.readline().lstrip("# ").strip()
    data = np.loadtxt(csv_path, delimiter=",", skiprows=2, ndmin=2)
    if data.size == 0 or data.shape[0] % 4:
        sys.exit(f"{csv_path}: expected four rows per cell")
    x, y, ux, uy = data[:, 1], data[:, 2], data[:, 3], data[:, 4]
    magnitude = np.hypot(ux, uy)
    peak = magnitude.max()
    if not np.isfinite(peak) or peak <= 0:
        sys.exit(f"{csv_path}: the mechanism has no finite motion")
    n_cells = data.shape[0] // 4
    first = 4 * np.arange(n_cells)
    # Each quadrilateral as two triangles over its own four vertices (fields may jump between cells).
    triangles = np.concatenate([np.stack([first, first + 1, first + 2], axis=1),
                                np.stack([first, first + 2, first + 3], axis=1)])
    triangulation = mtri.Triangulation(x, y, triangles)

    width = x.max() - x.min()
    height = y.max() - y.min()
    # The axes take the domain's shape: wide slopes in a wide figure, a tall column in a narrow one.
    aspect = height / width if width > 0 else 1.0
    plot_width = 8.0 if aspect < 1 else max(2.5, 6.0 / aspect)
    figure, axes = plt.subplots(figsize=(plot_width + 1.8, plot_width * aspect + 1.6))
    shading = axes.tripcolor(triangulation, magnitude / peak, shading="gouraud", cmap="viridis", vmin=0, vmax=1)
    # The outline of every cell, faint, so that the mesh and the geometry stay readable.
    for cell in range(n_cells):
        ring = list(range(4 * cell, 4 * cell + 4)) + [4 * cell]
        axes.plot(x[ring], y[ring], color="white", linewidth=0.15, alpha=0.5)
    # Arrows at the cell centres where the motion is at least a tenth of its peak.
    centre_x = x.reshape(-1, 4).mean(axis=1)
    centre_y = y.reshape(-1, 4).mean(axis=1)
    centre_ux = ux.reshape(-1, 4).mean(axis=1)
    centre_uy = uy.reshape(-1, 4).mean(axis=1)
    speed = np.hypot(centre_ux, centre_uy)
    # The largest arrow is a sixth of the domain's smaller side, and the arrows stand on a grid of
    # that spacing, one per square (its fastest cell): longer arrows, or arrows picked by cell
    # number where the cells are small, overlapped into a white patch over the slip band.
    spacing = min(width, height) / 6
    moving = np.flatnonzero(speed > 0.1 * peak)
    squares = {}
    for cell in moving:
        square = (int((centre_x[cell] - x.min()) // spacing), int((centre_y[cell] - y.min()) // spacing))
        if square not in squares or speed[cell] > speed[squares[square]]:
            squares[square] = cell
    chosen = np.array(sorted(squares.values()), dtype=int)
    axes.quiver(centre_x[chosen], centre_y[chosen], centre_ux[chosen], centre_uy[chosen], color="white",
                angles="xy", scale_units="xy", scale=peak / spacing, width=0.0025, headwidth=3.5)
    axes.set_aspect("equal")
    axes.set_xlabel("x [m]")
    axes.set_ylabel("y [m]")
    axes.set_title("\n".join(textwrap.wrap(title, 60)), fontsize=9)
    bar = figure.colorbar(shading, ax=axes, shrink=0.8)
    bar.set_label(f"|Δu| / {peak:.3g} m")
    figure.tight_layout()
    figure_files.save(figure, png_path)


if __name__ == "__main__":
    figure_files.run(main, __doc__)

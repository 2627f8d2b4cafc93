#!/usr/bin/python3
"""Draws limit_paths.png from summary.json (written by suffusion-fe): the continuation paths of the
run, the strength reduction factor lambda against the work of the loads omega for each factor of
safety, and t against omega for the erosion past its last converged step. A reached limit is a
filled star with its value; a path that stopped short ends in an open circle, "no limit".

Usage: plot_limit_paths.py SUMMARY.json OUT.png
"""
import json
import os
import sys

import figure_files
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def draw_path(axis, path, key, reached, label, color):
    """One path with its end: the limit (the largest value) or where it stopped."""
    omega = [point["omega"] for point in path]
    value = [point[key] for point in path]
    axis.plot(omega, value, ".-", color=color, label=label, linewidth=1, markersize=3)
    largest = max(range(len(value)), key=lambda k: value[k])
    if reached:
        axis.plot(omega[largest], value[largest], "*", color=color, markersize=11)
        axis.annotate(f"{value[largest]:.4g}", (omega[largest], value[largest]), textcoords="offset points",
                      xytext=(6, -12), fontsize=8, color=color)
    else:
        axis.plot(omega[-1], value[-1], "o", markerfacecolor="none", color=color, markersize=7)
        axis.annotate(f"no limit ({value[-1]:.4g})", (omega[-1], value[-1]), textcoords="offset points",
                      xytext=(-75, -14), fontsize=8, color=color)


def main(summary_path, png_path):
    with open(summary_path) as handle:
        summary = json.load(handle)
    reductions = [entry for entry in summary.get("fos_at", []) if "path" in entry]
    erosion = summary.get("erosion") or {}
    panels = [name for name, present in (("lambda", reductions), ("t", "path" in erosion)) if present]
    if not panels:
        sys.exit(f"{summary_path}: no continuation path")
    figure, axes = plt.subplots(len(panels), 1, figsize=(6.5, 3.2 * len(panels)), squeeze=False)
    scene = os.path.basename(summary.get("scene", ""))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for axis, panel in zip(axes[:, 0], panels):
        if panel == "lambda":
            for k, entry in enumerate(reductions):
                draw_path(axis, entry["path"], "lambda", entry["limit_reached"], entry["label"], colors[k % len(colors)])
            axis.set_ylabel("strength reduction factor λ")
            axis.set_title(f"{scene}: λ along the work-controlled paths", fontsize=10)
        else:
            draw_path(axis, erosion["path"], "t", erosion["limit_reached"], "erosion", "tab:brown")
            axis.set_ylabel("time t of the erosion")
            axis.set_title(f"{scene}: t past the last converged erosion step ({erosion['limit']})", fontsize=10)
        axis.set_xlabel("work of the loads ω = f·u [J/m in 2D, J in 3D]")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8, loc="lower right")
    figure.tight_layout()
    figure_files.save(figure, png_path)


if __name__ == "__main__":
    figure_files.run(main, __doc__)

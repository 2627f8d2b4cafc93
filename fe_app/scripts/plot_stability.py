#!/usr/bin/python3
"""Draws stability.png from stability.csv (written by suffusion-fe): the factor of safety and the
crest settlement against erosion progress (the largest fe in the mesh). The title names the scene
and its verdict from the summary.json beside the CSV (the folder's name without one).

Usage: plot_stability.py STABILITY.csv OUT.png
"""
import csv
import json
import os
import sys

import figure_files
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def title(csv_path):
    """'scene.prm: failure at t = ..., fe = ... %', or how the erosion ended; from summary.json."""
    directory = os.path.dirname(os.path.abspath(csv_path))
    try:
        with open(os.path.join(directory, "summary.json")) as handle:
            summary = json.load(handle)
        scene = os.path.basename(summary["scene"])
        erosion = summary["erosion"]
        if summary["failed"]:
            return (f"{scene}: failure at t = {summary['t_at_failure']:.4f}, "
                    f"fe = {100 * summary['fe_at_failure']:.2f} %")
        if erosion["completed"]:
            return f"{scene}: no failure up to t = {erosion['t_reached']:.4f}, fe = {100 * erosion['fe_max_reached']:.2f} %"
        stopped = f"{scene}: erosion stopped at t = {erosion['t_reached']:.4f}, fe = {100 * erosion['fe_max_reached']:.2f} %"
        # Without a factor of safety at the stop (strength reduction off) nothing tells a
        # failure of the dike from a limit of Newton's reach.
        if "fos_before_failure" not in summary:
            return stopped + ", no FoS there to judge"
        return stopped + ", not a failure of the dike"
    except (OSError, ValueError, KeyError, TypeError):
        return os.path.basename(directory)


def main(csv_path, png_path):
    with open(csv_path) as handle:
        rows = list(csv.DictReader(handle))
    if not rows:
        sys.exit(f"{csv_path}: no rows")
    fe = [100 * float(r["fe_max"]) for r in rows]
    settlement = [1000 * float(r["crest_settlement"]) for r in rows]
    fos_points = [(100 * float(r["fe_max"]), float(r["fos"])) for r in rows if r["fos"]]

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True)
    if fos_points:
        # Computed states only: the dotted line guides the eye, it is not computed in between.
        top.plot([p[0] for p in fos_points], [p[1] for p in fos_points], "o:", color="tab:blue")
        for fe_percent, fos in fos_points:
            top.annotate(f"{fos:.3f}", (fe_percent, fos), textcoords="offset points", xytext=(6, 6), fontsize=8)
    else:
        # Above the FoS = 1 line, which an empty panel centres.
        top.text(0.5, 0.65, "no factor of safety computed", transform=top.transAxes, ha="center", color="gray")
    top.margins(y=0.15)  # room for the labels above the highest point
    top.axhline(1.0, color="tab:red", linewidth=0.8, linestyle="--")
    top.set_ylabel("factor of safety")
    top.grid(alpha=0.3)
    bottom.plot(fe, settlement, ".-", color="tab:brown")
    bottom.set_xlabel("largest eroded fraction fe in the zone [%]")
    bottom.set_ylabel("crest settlement since gravity [mm]")
    bottom.grid(alpha=0.3)
    top.set_title(title(csv_path), fontsize=10)
    figure.tight_layout()
    figure_files.save(figure, png_path)


if __name__ == "__main__":
    figure_files.run(main, __doc__)

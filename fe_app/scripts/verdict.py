"""The verdict table of an erosion run: factors of safety against erosion progress, the failure,
the wall time and where the outputs are.

usage: verdict.py OUTPUT_DIR [OUTPUT_DIR ...]   (each a suffusion-fe output folder)"""
import json
import math
import os
import sys


def number(value, digits):
    return "-" if value is None else f"{value:.{digits}f}"


def motion_at_limit(summary):
    """How far the monitor moved in the strongest-reduced trial that held, against the unreduced
    gravity loading's motion: a mechanism forming near the limit shows as a motion that grows
    well above 1, a trial stopped before one forms as a motion barely above 1
    (fe_app/docs/validation.md, the verdict table). Rebuilt trials start from zero displacement,
    as the gravity loading does, so the two compare."""
    gravity = summary.get("monitor_displacement_gravity")
    entries = summary.get("fos_at", [])
    if not gravity or not entries or entries[0]["t"] != 0:
        return ""
    held = [trial for trial in entries[0].get("trials", []) if trial["held"] and trial.get("monitor_motion")]
    scale = math.hypot(*gravity)
    if not held or not scale > 0:
        return ""
    strongest = max(held, key=lambda trial: trial["factor"])
    return (f"  (monitor motion at F = {strongest['factor']:.4f}: {strongest['monitor_motion'] / scale:.2f} × "
            f"that at F = 1)")


def limit(entry):
    """Whether a factor of safety found along a continuation path is a limit point."""
    if "limit_reached" not in entry:
        return ""
    if entry["limit_reached"]:
        return f"  (limit point: {entry['limit']})"
    return f"  (no limit reached: {entry['limit']}; the largest lambda, a lower bound)"


def verdict(folder):
    with open(f"{folder}/summary.json") as file:
        summary = json.load(file)
    entries = summary.get("fos_at", [])
    initial = limit(entries[0]) if entries and entries[0]["t"] == 0 else ""
    rows = [("FoS before erosion", number(summary.get("fos_initial"), 3) + motion_at_limit(summary) + initial)]
    for entry in entries[1:]:
        when = f"t = {entry['t']:.4f}"
        if not entry["label"].startswith("t ="):
            when = f"{entry['label']}, {when}"
        rows.append((f"FoS at fe max {100 * entry['fe_max']:.2f} % ({when})", number(entry["fos"], 3) + limit(entry)))
    erosion = summary.get("erosion", {})
    if summary.get("failed"):
        rows.append(("failure", f"t = {summary['t_at_failure']:.4f}, fe max {100 * summary['fe_at_failure']:.2f} % "
                                f"({summary.get('failure_evidence', '')})"))
    elif "limit_reached" in erosion:
        rows.append(("failure", f"none found: past its stop at t = {erosion['t_reached']:.4f} the erosion's path reached "
                                f"no limit ({erosion['limit']}) up to t = {erosion['path'][-1]['t']:.4f}"))
    elif "fos_before_failure" in summary:
        rows.append(("failure", f"none: erosion stopped at t = {erosion['t_reached']:.4f} "
                                f"(fe max {100 * erosion['fe_max_reached']:.2f} %) with FoS "
                                f"{summary['fos_before_failure']:.3f} there (a local or numerical stop)"))
    elif erosion.get("completed"):
        rows.append(("failure", f"none up to t = {erosion['t_reached']:.4f} (fe max {100 * erosion['fe_max_reached']:.2f} %)"))
    else:
        rows.append(("failure", f"none; erosion stopped at t = {erosion.get('t_reached', 0):.4f}: {erosion.get('reason', '')}"))
    rows.append(("wall time", f"{summary['wall_seconds']:.1f} s on {summary['ranks']} rank(s) × {summary.get('threads_per_rank', 1)} thread(s), "
                              f"{summary['newton_iterations_total']} Newton iterations"))
    paths = ", limit_paths.png" if os.path.exists(f"{folder}/limit_paths.png") else ""
    rows.append(("outputs", f"{folder}/ (summary.json, stability.csv/png, mechanism.png{paths}, solution-*.vtu)"))
    width = max(len(label) for label, _ in rows)
    print(f"{summary['scene']}")
    for label, value in rows:
        print(f"  {label.ljust(width)}  {value}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for folder in sys.argv[1:]:
        verdict(folder)

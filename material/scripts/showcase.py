#!/usr/bin/env python3
"""The material-point showcase: the seed card's drained triaxials (50/100/200 kPa) and the seven
erosion paths, a table of verdicts, and the analogues of the seed's Figs. 7a and 8 as PNG.

Run with the system python (/usr/bin/python3, which has Debian's matplotlib):
    /usr/bin/python3 material/scripts/showcase.py --bin build/bin --out results/material --figures material/figures
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

ETAS = [0.0, 0.31, 0.57, 0.72, 0.75, 0.78, 0.86]
PRESSURES = [50e3, 100e3, 200e3]


def run_point(binary, card, out, test, extra):
    csv_path = os.path.join(out, test + "_" + "_".join(extra).replace("--", "").replace(" ", "") + ".csv")
    summary_path = csv_path[:-4] + ".json"
    command = [os.path.join(binary, "suffusion-point"), "--card", card, "--test", test,
               "--out", csv_path, "--summary", summary_path] + extra
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    with open(csv_path) as f:
        rows = [{k: (float(v) if k != "stage" else v) for k, v in r.items()} for r in csv.DictReader(f)]
    with open(summary_path) as f:
        return rows, json.load(f)


def envelope_angle(peaks):
    """Least-squares Mohr–Coulomb envelope t = s sin(phi) + c cos(phi) through (s, t) at the peaks."""
    n = len(peaks)
    s = [p[0] for p in peaks]
    t = [p[1] for p in peaks]
    ms, mt = sum(s) / n, sum(t) / n
    slope = sum((a - ms) * (b - mt) for a, b in zip(s, t)) / sum((a - ms) ** 2 for a in s)
    return math.degrees(math.asin(slope))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", default="build/bin")
    parser.add_argument("--card", default="material/cards/seed_table2.json")
    parser.add_argument("--out", default="results/material", help="CSV and JSON of every run")
    parser.add_argument("--figures", default="material/figures", help="the PNG figures")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    os.makedirs(args.figures, exist_ok=True)

    card_name = os.path.splitext(os.path.basename(args.card))[0]
    print("Drained triaxials of the card %s" % card_name)
    triaxials, peaks = {}, []
    for p0 in PRESSURES:
        rows, summary = run_point(args.bin, args.card, args.out, "drained-triaxial", ["--p0", "%g" % p0])
        triaxials[p0] = rows
        top = max(rows, key=lambda r: r["eta"])
        peaks.append((0.5 * (top["sigma_axial"] + top["sigma_lateral"]), 0.5 * (top["sigma_axial"] - top["sigma_lateral"])))
        print("  p0 = %3.0f kPa: peak eta %.3f (%.1f deg) at eps_1 = %.2f %%, max contraction %.3f %%, final eta %.3f"
              % (p0 / 1e3, summary["peak_eta"], summary["peak_friction_deg"], 100 * top["eps_axial"],
                 100 * max(r["eps_vol"] for r in rows), summary["final_eta"]))
    print("  Mohr-Coulomb envelope of the peaks: phi = %.1f deg (seed: 24.1)" % envelope_angle(peaks))

    print("\nErosion to fe = 5 % at constant stress from the seed's seven stress ratios")
    print("| eta | verdict | fe at failure | eps_1 at end | eps_v at end |")
    print("|---|---|---|---|---|")
    erosions, failed, degraded_peaks = {}, {}, []
    for eta in ETAS:
        rows, summary = run_point(args.bin, args.card, args.out, "erosion",
                                  ["--eta", "%g" % eta, "--continue-axial-strain", "0.25"])
        erosions[eta] = rows
        # The verdict is the erosion's: a run that fails only in the triaxial after it (on some
        # cards its first step finds no equilibrium from the exactly isotropic eroded state) eroded
        # to fe = 5 % stably.
        failed[eta] = summary["failed"] and "triaxial-after-erosion" not in (summary.get("failure_reason") or "")
        verdict = "failure" if failed[eta] else "stable"
        if summary["failed"] and not failed[eta]:
            verdict += " (then %s)" % summary["failure_reason"]
        fe = "%.2f %%" % (100 * summary["fe_at_failure"]) if summary["fe_at_failure"] is not None else "-"
        end = [r for r in rows if r["stage"] in ("erosion", "loading")][-1]
        print("| %.2f | %s | %s | %.3f %% | %.3f %% |" % (eta, verdict, fe, 100 * end["eps_axial"], 100 * end["eps_vol"]))
        after = [r for r in rows if r["stage"] == "triaxial-after-erosion"]
        if after:
            degraded_peaks.append(max(r["eta"] for r in after))
    if degraded_peaks:
        # The strength of a degraded sample: the peak of its triaxial after erosion (the samples
        # soften a little after it, the seed card's from 0.753 to 0.738).
        eta = max(degraded_peaks)
        print("  degraded samples, peak eta of the triaxial after erosion: %.3f (%.1f deg; seed 19.3)"
              % (eta, math.degrees(math.asin(3 * eta / (6 + eta)))))

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is missing: run with /usr/bin/python3 (Debian's python3-matplotlib)", file=sys.stderr)
        return 1

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    for p0, rows in triaxials.items():
        x = [100 * r["eps_axial"] for r in rows]
        top.plot(x, [r["eta"] for r in rows], label="%.0f kPa" % (p0 / 1e3))
        bottom.plot(x, [-100 * r["eps_vol"] for r in rows])
    top.set_ylabel("eta = q/p")
    bottom.set_ylabel("dV/V (%)  (dilation > 0)")
    bottom.set_xlabel("axial strain (%)")
    top.legend()
    top.set_title("Chang-Hicher, card %s: drained triaxials" % card_name)
    figure.tight_layout()
    figure.savefig(os.path.join(args.figures, "drained_triaxials.png"), dpi=120)

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    for eta, rows in erosions.items():
        rows = [r for r in rows if r["stage"] == "erosion"]
        if not rows:
            continue
        x = [100 * r["fe"] for r in rows]
        e1 = [100 * (r["eps_axial"] - rows[0]["eps_axial"]) for r in rows]
        ev = [-100 * (r["eps_vol"] - rows[0]["eps_vol"]) for r in rows]
        style = "--" if failed[eta] else "-"  # dashed: failure, as in the seed's figures
        top.plot(x, e1, style, label="eta = %.2f" % eta)
        bottom.plot(x, ev, style)
    top.set_ylabel("axial strain during erosion (%)")
    bottom.set_ylabel("dV/V during erosion (%)  (dilation > 0)")
    bottom.set_xlabel("eroded fraction fe (%)")
    top.legend(fontsize=8)
    top.set_title("Erosion at constant stress (analogue of seed Fig. 7a)")
    figure.tight_layout()
    figure.savefig(os.path.join(args.figures, "erosion_paths.png"), dpi=120)
    print("\nFigures: %s/drained_triaxials.png, %s/erosion_paths.png" % (args.figures, args.figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())

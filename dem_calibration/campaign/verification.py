#!/usr/bin/env python3
"""The calibrated Chang-Hicher law against the DEM's extractions (the seed's section 4 redone).

For every row of the campaign's extractions.csv (one per criterion and stress ratio) the law is run
once per distinct eta with suffusion-point --test erosion at 100 kPa to the DEM's extraction end,
and the verdicts, fe at failure and the strains accumulated during extraction of both models are
written to one CSV (atomically: a temporary name, then a rename). Figures: analogues of the seed's
Fig. 7 (axial strain against fe: law, DEM size, DEM size-load), a summary against eta (strains at
the end of extraction and fe at failure), and Fig. 8 (extraction and the triaxial that follows, in
(q/p, e1), (dV/V, e1), (n, e1)), DEM and law on the same axes.

Run with the system python (/usr/bin/python3, which has Debian's matplotlib):
    /usr/bin/python3 dem_calibration/campaign/verification.py --bin build/bin \\
        --campaign dem_calibration/results/campaign_10000 --card material/cards/dem_calibrated.json \\
        --compare-card material/cards/seed_table2.json \\
        --out dem_calibration/results/verification.csv --figures dem_calibration/results/verification

CSV columns: eta, dem_failed, dem_fe_at_failure, ch_failed, ch_fe_at_failure, criterion,
dem_fe_final, dem_eps_axial_extraction, dem_eps_vol_extraction, ch_eps_axial_erosion,
ch_eps_vol_erosion, then (with --compare-card) the same four ch_ quantities for that card with the
prefix ch2_. Booleans are true/false; strains are fractions, compression positive (the contract's
convention), and are the change between the start and the end of extraction (for a failure: the
last equilibrium the model reached). A law that finds no equilibrium while loading to eta fails at
fe = 0, as the DEM reports a sample that fails at its first removal. A cell is empty where the value does not exist (fe at failure
of a stable sample, strains of a sample that failed before its first removal).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

P0 = 100e3


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(text):
    return float(text) if text not in ("", None) else None


def cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(float(value))


def dem_run(campaign, criterion, eta):
    """Rows of the DEM's extraction run split into loading, extraction and the triaxial after it."""
    path = os.path.join(campaign, "runs", "erode_100kPa_%s_eta%.2f.csv" % (criterion, eta))
    rows = [r for r in read_csv(path) if r["stage"] != "final"]
    for r in rows:
        for k in ("eps_axial", "eps_vol", "eta", "porosity", "fe"):
            r[k] = float(r[k])
    ext = [i for i, r in enumerate(rows) if r["stage"] == "extraction"]
    if not ext:
        return {"before": rows, "extraction": [], "after": [], "path": path}
    first, last = ext[0], ext[-1]
    # The extraction starts from the last state before the first removal (the hold).
    return {"before": rows[:first], "extraction": [rows[first - 1]] + rows[first:last + 1],
            "after": rows[last + 1:], "path": path}


def law_run(binary, card, scratch, tag, eta, fe_max, extra=()):
    base = os.path.join(scratch, "%s_eta%.2f%s" % (tag, eta, "_continued" if extra else ""))
    command = [os.path.join(binary, "suffusion-point"), "--card", card, "--test", "erosion",
               "--eta", repr(eta), "--p0", "%g" % P0, "--fe-max", repr(fe_max),
               "--out", base + ".csv", "--summary", base + ".json"] + list(extra)
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    rows = read_csv(base + ".csv")
    for r in rows:
        for k in ("eps_axial", "eps_vol", "eta", "e", "fe"):
            r[k] = float(r[k])
    with open(base + ".json") as f:
        summary = json.load(f)
    if summary["failed"] and summary["fe_at_failure"] is None:
        # No equilibrium already while loading to eta: the sample cannot carry the stress before
        # any extraction, which the DEM reports as a failure at fe = 0.
        summary["fe_at_failure"] = 0.0
    loading = [r for r in rows if r["stage"] in ("start", "loading")]
    erosion = [r for r in rows if r["stage"] == "erosion"]
    if erosion:
        erosion = [loading[-1]] + erosion
    after = [r for r in rows if r["stage"] == "triaxial-after-erosion"]
    return {"summary": summary, "loading": loading, "erosion": erosion, "after": after}


def change(path):
    if len(path) < 1:
        return None, None
    return (path[-1]["eps_axial"] - path[0]["eps_axial"], path[-1]["eps_vol"] - path[0]["eps_vol"])


def write_atomically(path, header, rows):
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".verification-", suffix=".csv.tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", newline="") as f:
            writer = csv.writer(f, lineterminator="\n")
            writer.writerow(header)
            writer.writerows(rows)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", default="build/bin", help="directory holding suffusion-point")
    parser.add_argument("--campaign", default="dem_calibration/results/campaign_10000")
    parser.add_argument("--card", default="material/cards/dem_calibrated.json")
    parser.add_argument("--compare-card", default="", help="a second card (columns ch2_*), e.g. the seed's")
    parser.add_argument("--out", default="dem_calibration/results/verification.csv")
    parser.add_argument("--figures", default="dem_calibration/results/verification")
    parser.add_argument("--scratch", default="", help="the law's run files (default: a temporary folder)")
    args = parser.parse_args()

    extractions = read_csv(os.path.join(args.campaign, "extractions.csv"))
    if not extractions:
        print("%s: no rows" % os.path.join(args.campaign, "extractions.csv"), file=sys.stderr)
        return 2
    # The DEM's extraction end: the fe every stable sample reached (the last batch overshoots 5 %).
    fe_max = max(float(r["fe_final"]) for r in extractions)
    etas = sorted({float(r["eta"]) for r in extractions})
    scratch = args.scratch or tempfile.mkdtemp(prefix="suffusion-verification-")
    os.makedirs(scratch, exist_ok=True)

    cards = [("ch", args.card)] + ([("ch2", args.compare_card)] if args.compare_card else [])
    law = {tag: {eta: law_run(args.bin, card, scratch, tag, eta, fe_max) for eta in etas} for tag, card in cards}

    header = ["eta", "dem_failed", "dem_fe_at_failure", "ch_failed", "ch_fe_at_failure", "criterion",
              "dem_fe_final", "dem_eps_axial_extraction", "dem_eps_vol_extraction",
              "ch_eps_axial_erosion", "ch_eps_vol_erosion"]
    if args.compare_card:
        header += ["ch2_failed", "ch2_fe_at_failure", "ch2_eps_axial_erosion", "ch2_eps_vol_erosion"]
    table, dem = [], {}
    for r in extractions:
        eta, criterion = float(r["eta"]), r["criterion"]
        if r["outcome"] not in ("stable", "failure"):
            print("%s: outcome %r is neither stable nor failure" % (args.campaign, r["outcome"]), file=sys.stderr)
            return 2
        run = dem_run(args.campaign, criterion, eta)
        dem[(criterion, eta)] = dict(run, failed=r["outcome"] == "failure", fe_at_failure=num(r["fe_at_failure"]))
        d1, dv = change(run["extraction"])
        line = [r["eta"], cell(r["outcome"] == "failure"), cell(num(r["fe_at_failure"]))]
        c = law["ch"][eta]
        c1, cv = change(c["erosion"])
        line += [cell(bool(c["summary"]["failed"])), cell(c["summary"]["fe_at_failure"]), criterion,
                 cell(num(r["fe_final"])), cell(d1), cell(dv), cell(c1), cell(cv)]
        if args.compare_card:
            c = law["ch2"][eta]
            c1, cv = change(c["erosion"])
            line += [cell(bool(c["summary"]["failed"])), cell(c["summary"]["fe_at_failure"]), cell(c1), cell(cv)]
        table.append(line)
    write_atomically(args.out, header, table)
    print("law runs to fe = %.6f in %s; table %s" % (fe_max, scratch, args.out))

    # The table as markdown (for the README).
    def fe_text(failed, fe):
        return "failure at %.2f %%" % (100 * fe) if failed else "stable"
    criteria = sorted({r["criterion"] for r in extractions})
    head = "| eta | " + " | ".join("DEM %s" % c for c in criteria) + " | law (%s) |" % os.path.basename(args.card)
    if args.compare_card:
        head += " law (%s) |" % os.path.basename(args.compare_card)
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    for eta in etas:
        parts = ["%.2f" % eta]
        for c in criteria:
            d = dem.get((c, eta))
            parts.append(fe_text(d["failed"], d["fe_at_failure"]) if d else "-")
        for tag, _ in cards:
            s = law[tag][eta]["summary"]
            parts.append(fe_text(s["failed"], s["fe_at_failure"]))
        print("| " + " | ".join(parts) + " |")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is missing: run with /usr/bin/python3 (Debian's python3-matplotlib)", file=sys.stderr)
        return 1
    os.makedirs(args.figures, exist_ok=True)
    colours = {eta: plt.cm.viridis(i / max(1, len(etas) - 1)) for i, eta in enumerate(etas)}
    law_label = "law, card %s" % os.path.splitext(os.path.basename(args.card))[0]
    law2_label = "law, card %s" % os.path.splitext(os.path.basename(args.compare_card))[0] if args.compare_card else ""

    # Fig. 7 analogue: axial strain during extraction against fe; (a) law, (b) DEM size, (c) DEM size-load.
    figure, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharex=True, sharey=True)
    panels = [("(a) " + law_label, [(eta, law["ch"][eta]["erosion"], law["ch"][eta]["summary"]["failed"]) for eta in etas])]
    for c in criteria:
        panels.append(("(%s) DEM, %s criterion" % ("bc"[len(panels) - 1], c.replace("size-load", "size and load")),
                       [(eta, dem[(c, eta)]["extraction"], dem[(c, eta)]["failed"]) for eta in etas if (c, eta) in dem]))
    smallest = 1e-5
    for ax, (title, paths) in zip(axes, panels):
        for eta, path, failed in paths:
            if len(path) < 2:
                ax.plot([], [], color=colours[eta], label="eta = %.2f (failed at the start)" % eta)
                continue
            x = [100 * (r["fe"]) for r in path]
            y = [max(100 * (r["eps_axial"] - path[0]["eps_axial"]), smallest) for r in path]
            ax.plot(x, y, "--" if failed else "-", color=colours[eta], label="eta = %.2f" % eta)
            ax.plot(x[-1], y[-1], "x" if failed else "o", color=colours[eta])
        ax.set_yscale("log")
        ax.set_ylim(smallest, 30)
        ax.set_title(title)
        ax.set_xlabel("extracted mass fe (%)")
        ax.grid(True, which="major", alpha=0.3)
    axes[0].set_ylabel("axial strain during extraction, e1 - e1(fe = 0) (%)")
    axes[0].legend(fontsize=8, loc="upper left", ncol=2)
    figure.suptitle("Extraction at constant stress, p0 = 100 kPa (analogue of the seed's Fig. 7): "
                    "solid/o stable to fe = %.1f %%, dashed/x failure; strains below 1e-5 %% on the axis floor;\n"
                    "DEM at eta = 1.05 fails before the first removal (no curve)" % (100 * fe_max), fontsize=10)
    figure.tight_layout()
    figure.savefig(os.path.join(args.figures, "fig7_extraction_axial.png"), dpi=110)
    plt.close(figure)

    # Summary against eta: strains at the end of extraction and fe at failure.
    figure, axes = plt.subplots(1, 3, figsize=(15, 4.6), sharex=True)
    series = [("DEM, size", "tab:red", "s", lambda eta: dem.get(("size", eta))),
              ("DEM, size and load", "tab:orange", "D", lambda eta: dem.get(("size-load", eta)))]
    def law_point(tag):
        def get(eta):
            run = law[tag][eta]
            return {"extraction": run["erosion"], "failed": bool(run["summary"]["failed"]),
                    "fe_at_failure": run["summary"]["fe_at_failure"]}
        return get
    series.append((law_label, "tab:blue", "o", law_point("ch")))
    if args.compare_card:
        series.append((law2_label, "tab:cyan", "^", law_point("ch2")))
    for label, colour, marker, get in series:
        for panel in range(3):
            points = []
            for eta in etas:
                d = get(eta)
                if d is None:
                    continue
                e1, ev = change(d["extraction"]) if len(d["extraction"]) > 1 else (None, None)
                if panel == 0:
                    y = None if e1 is None else 100 * e1
                elif panel == 1:
                    y = None if ev is None else -100 * ev
                else:
                    y = 100 * d["fe_at_failure"] if d["failed"] else 100 * fe_max
                if y is not None:
                    points.append((eta, y, d["failed"]))
            ax = axes[panel]
            ax.plot([p[0] for p in points], [p[1] for p in points], "-", color=colour, alpha=0.4, lw=1)
            ax.plot([p[0] for p in points if not p[2]], [p[1] for p in points if not p[2]], marker, ls="none",
                    color=colour, mfc="none", ms=7, label=label + ", stable" if panel == 0 else None)
            ax.plot([p[0] for p in points if p[2]], [p[1] for p in points if p[2]], marker, ls="none",
                    color=colour, ms=7, label=label + ", failure" if panel == 0 else None)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("axial strain during extraction (%)")
    axes[0].set_title("(a) axial strain at the end of extraction")
    axes[1].set_yscale("symlog", linthresh=0.01)
    axes[1].axhline(0, color="0.5", lw=0.5)
    axes[1].set_ylabel("dV/V during extraction (%), dilation > 0 (symmetric log)")
    axes[1].set_title("(b) volumetric strain at the end of extraction")
    axes[2].set_ylabel("fe at failure (%)")
    axes[2].set_title("(c) fe at failure (open: stable to fe = %.1f %%)" % (100 * fe_max))
    axes[2].set_ylim(-0.2, 100 * fe_max + 0.5)
    for ax in axes:
        ax.set_xlabel("stress ratio eta = q/p during extraction")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left")
    figure.suptitle("DEM extractions and the law at p0 = 100 kPa (filled: failure, strain at the last equilibrium)",
                    fontsize=10)
    figure.tight_layout()
    figure.savefig(os.path.join(args.figures, "fig7_summary_against_eta.png"), dpi=110)
    plt.close(figure)

    # Fig. 8 analogue: intact triaxial (thick), extraction and the triaxial after it, law and DEM size-load.
    continued = {eta: law_run(args.bin, args.card, scratch, "ch", eta, fe_max, ["--continue-axial-strain", "0.25"])
                 for eta in etas}
    intact_law = os.path.join(scratch, "ch_intact_triaxial")
    subprocess.run([os.path.join(args.bin, "suffusion-point"), "--card", args.card, "--test", "drained-triaxial",
                    "--p0", "%g" % P0, "--axial-strain", "0.25", "--out", intact_law + ".csv"],
                   check=True, stdout=subprocess.DEVNULL)
    intact_law = [{k: float(v) for k, v in r.items() if k != "stage"} for r in read_csv(intact_law + ".csv")]
    intact_dem = [r for r in read_csv(os.path.join(args.campaign, "runs", "triaxial_intact_100kPa.csv"))
                  if r["stage"] != "final"]
    intact_dem = [{k: float(r[k]) for k in ("eps_axial", "eps_vol", "eta", "porosity")} for r in intact_dem]

    figure, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharex=True)
    def draw(rows, key_n, style, colour, lw, alpha=1.0, label=None):
        x = [100 * r["eps_axial"] for r in rows]
        axes[0].plot(x, [r["eta"] for r in rows], style, color=colour, lw=lw, alpha=alpha, label=label)
        axes[1].plot(x, [-100 * r["eps_vol"] for r in rows], style, color=colour, lw=lw, alpha=alpha)
        axes[2].plot(x, [key_n(r) for r in rows], style, color=colour, lw=lw, alpha=alpha)
    law_n = lambda r: r["e"] / (1 + r["e"])
    dem_n = lambda r: r["porosity"]
    draw(intact_dem, dem_n, "-", "0.55", 3, label="DEM intact")
    draw(intact_law, law_n, "-", "black", 3, label="law intact")
    for eta in etas:
        d = dem.get(("size-load", eta))
        if d and len(d["extraction"]) > 1:
            path = d["extraction"] + d["after"]
            draw(path, dem_n, ":", colours[eta], 1.3)
            end = d["extraction"][-1]
            for ax, y in zip(axes, (end["eta"], -100 * end["eps_vol"], dem_n(end))):
                ax.plot(100 * end["eps_axial"], y, "x" if d["failed"] else "s", color=colours[eta], mfc="none")
        c = continued[eta]
        if len(c["erosion"]) > 1:
            draw(c["erosion"] + c["after"], law_n, "-", colours[eta], 1.3, label="eta = %.2f" % eta)
            end = c["erosion"][-1]
            failed = bool(c["summary"]["failed"])
            for ax, y in zip(axes, (end["eta"], -100 * end["eps_vol"], law_n(end))):
                ax.plot(100 * end["eps_axial"], y, "x" if failed else "o", color=colours[eta])
    axes[0].plot([], [], "-", color="0.3", label="law (solid, o: end of extraction)")
    axes[0].plot([], [], ":", color="0.3", label="DEM size-load (dotted, s)")
    axes[0].plot([], [], "x", color="0.3", label="x: failure during extraction")
    axes[0].set_ylabel("stress ratio q/p")
    axes[1].set_ylabel("dV/V (%)  (dilation > 0)")
    axes[2].set_ylabel("porosity n")
    for ax, t in zip(axes, ("(a) stress ratio", "(b) volumetric strain", "(c) porosity")):
        ax.set_title(t)
        ax.set_xlabel("axial strain e1 (%)")
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, 25)
    axes[0].legend(fontsize=7, loc="lower right", ncol=2)
    figure.suptitle("Extraction to fe = %.1f %% at constant stress, then drained triaxial to e1 = 25 %%, p0 = 100 kPa "
                    "(analogue of the seed's Fig. 8; %s)" % (100 * fe_max, law_label), fontsize=10)
    figure.tight_layout()
    figure.savefig(os.path.join(args.figures, "fig8_extraction_then_triaxial.png"), dpi=110)
    plt.close(figure)
    print("figures in %s" % args.figures)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Regenerates the seed's DEM campaign (section 2 of the seed paper) with suffusion-dem.

Samples at 50/100/200 kPa; intact drained triaxials; extractions to fe_max from the seed's eta values
with both criteria at 100 kPa (continued triaxials of the stable size-load samples); extractions at
eta = 0 at 50 and 200 kPa followed by triaxials (degraded envelope); Mohr-Coulomb envelopes.
Writes CSV/JSON runs under OUT/runs, the figures (PNG) and summary.csv / summary.md under OUT.

    /usr/bin/python3 dem_calibration/campaign/run_campaign.py --bin build/bin --n 10000 \
        --out dem_calibration/results --jobs 2
"""
import argparse
import concurrent.futures as futures
import csv
import json
import math
import os
import subprocess
import sys
import time

ETAS = [0.0, 0.31, 0.57, 0.72, 0.75, 0.78, 0.86]
PRESSURES = [50e3, 100e3, 200e3]


def run(cmd, log):
    t0 = time.time()
    with open(log, "w") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    if rc != 0:
        raise RuntimeError("failed (%d): %s (see %s)" % (rc, " ".join(cmd), log))
    return time.time() - t0


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    out = []
    for r in rows:
        out.append({k: (float(v) if k != "stage" else v) for k, v in r.items()})
    return out


def friction_deg(eta):
    return math.degrees(math.asin(max(-1.0, min(1.0, 3 * eta / (6 + eta)))))


def envelope(points):
    """Least-squares q = M p through the origin (cohesionless Mohr-Coulomb); returns phi (deg), M."""
    num = sum(p * q for p, q in points)
    den = sum(p * p for p, q in points)
    m = num / den
    return friction_deg(m), m


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--out", default="dem_calibration/results")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per run")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--compaction-friction", type=float, default=0.0)
    ap.add_argument("--inertial-number", type=float, default=1e-3)
    ap.add_argument("--axial-strain", type=float, default=0.25)
    ap.add_argument("--fe-max", type=float, default=0.05)
    ap.add_argument("--batch-fe", type=float, default=0.0025)
    ap.add_argument("--budget", type=int, default=60000)
    ap.add_argument("--one-at-a-time", action="store_true",
                    help="also run eta=0.57 size-load one particle at a time (batch comparison)")
    ap.add_argument("--etas", default=",".join("%g" % e for e in ETAS),
                    help="comma-separated eta values of the 100 kPa extractions (seed's by default)")
    ap.add_argument("--continue-etas", default=None,
                    help="comma-separated eta values whose size-load extraction is followed by a continued "
                         "triaxial (default: all)")
    ap.add_argument("--force", action="store_true", help="rerun runs whose summary already exists")
    ap.add_argument("--plots-only", action="store_true")
    a = ap.parse_args()
    ETAS[:] = [float(x) for x in a.etas.split(",")]
    continue_etas = ETAS if a.continue_etas is None else [float(x) for x in a.continue_etas.split(",")]

    exe = os.path.join(a.bin, "suffusion-dem")
    runs = os.path.join(a.out, "runs")
    os.makedirs(runs, exist_ok=True)
    common = ["--threads", str(a.threads), "--no-progress"]
    t_start = time.time()

    def pack_path(p):
        return os.path.join(runs, "pack_%dkPa.pack" % (p / 1e3))

    jobs = []
    if not a.plots_only:
        # 1. Samples.
        with futures.ThreadPoolExecutor(a.jobs) as pool:
            fs = [pool.submit(run, [exe, "pack", "--n", str(a.n), "--p0", str(p), "--seed", str(a.seed),
                                    "--compaction-friction", str(a.compaction_friction), "--out", pack_path(p),
                                    "--summary", pack_path(p).replace(".pack", ".json")] + common,
                              pack_path(p).replace(".pack", ".log")) for p in PRESSURES
                  if a.force or not os.path.exists(pack_path(p))]
            for f in fs:
                f.result()
        # 2-4. Triaxials and extractions, longest first.
        for p in PRESSURES:
            name = os.path.join(runs, "triaxial_intact_%dkPa" % (p / 1e3))
            jobs.append([exe, "triaxial", "--in", pack_path(p), "--p3", str(p), "--axial-strain", str(a.axial_strain),
                         "--inertial-number", str(a.inertial_number), "--out", name + ".csv",
                         "--summary", name + ".json"])
        for crit in ["size-load", "size"]:
            for eta in ETAS:
                name = os.path.join(runs, "erode_100kPa_%s_eta%.2f" % (crit, eta))
                cmd = [exe, "erode", "--in", pack_path(100e3), "--eta", str(eta), "--criterion", crit,
                       "--fe-max", str(a.fe_max), "--batch-fe", str(a.batch_fe), "--budget", str(a.budget),
                       "--inertial-number", str(a.inertial_number), "--out", name + ".csv",
                       "--summary", name + ".json", "--removed", name + "_removed.csv"]
                if crit == "size-load" and any(abs(eta - c) < 1e-9 for c in continue_etas):
                    cmd += ["--continue-axial-strain", str(a.axial_strain)]
                jobs.append(cmd)
        for p in [50e3, 200e3]:
            name = os.path.join(runs, "erode_%dkPa_size-load_eta0.00" % (p / 1e3))
            jobs.append([exe, "erode", "--in", pack_path(p), "--eta", "0", "--criterion", "size-load",
                         "--fe-max", str(a.fe_max), "--batch-fe", str(a.batch_fe), "--budget", str(a.budget),
                         "--inertial-number", str(a.inertial_number), "--continue-axial-strain", str(a.axial_strain),
                         "--out", name + ".csv", "--summary", name + ".json", "--removed", name + "_removed.csv"])
        if a.one_at_a_time:
            name = os.path.join(runs, "erode_100kPa_size-load_eta0.57_one-at-a-time")
            jobs.append([exe, "erode", "--in", pack_path(100e3), "--eta", "0.57", "--criterion", "size-load",
                         "--fe-max", str(a.fe_max), "--batch-fe", "0", "--budget", str(a.budget),
                         "--inertial-number", str(a.inertial_number), "--out", name + ".csv",
                         "--summary", name + ".json", "--removed", name + "_removed.csv"])
        summary_of = lambda cmd: cmd[cmd.index("--summary") + 1]
        jobs = [cmd for cmd in jobs if a.force or not os.path.exists(summary_of(cmd))]
        with futures.ThreadPoolExecutor(a.jobs) as pool:
            fs = {pool.submit(run, cmd + common, cmd[cmd.index("--out") + 1].replace(".csv", ".log")): cmd for cmd in jobs}
            for f in futures.as_completed(fs):
                cmd = fs[f]
                print("%7.1f s  %s" % (f.result(), os.path.basename(cmd[cmd.index("--out") + 1])), flush=True)
    # Campaign cost: the sum of the runs' own wall times (runs may come from several invocations).
    wall = 0.0
    for f in os.listdir(runs):
        if f.endswith(".json"):
            wall += json.load(open(os.path.join(runs, f))).get("wall_seconds", 0.0)
    print("this invocation: %.0f s" % (time.time() - t_start))
    report(a, runs, wall)


def report(a, runs, wall):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = a.out
    load = lambda name: read_csv(os.path.join(runs, name + ".csv"))
    summ = lambda name: json.load(open(os.path.join(runs, name + ".json")))
    pack100 = json.load(open(os.path.join(runs, "pack_100kPa.json")))

    # Intact triaxials.
    intact = {p: load("triaxial_intact_%dkPa" % (p / 1e3)) for p in PRESSURES}
    tri = [r for r in intact[100e3] if r["stage"] == "triaxial"]
    late = [r["eta"] for r in tri if r["eps_axial"] >= a.axial_strain - 0.05]
    eta_cs = sum(late) / len(late)
    peaks = {p: max(intact[p], key=lambda r: r["eta"]) for p in PRESSURES}
    phi_intact, m_intact = envelope([(peaks[p]["p"], peaks[p]["q"]) for p in PRESSURES])

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for p in PRESSURES:
        rs = [r for r in intact[p] if r["stage"] == "triaxial"]
        ax[0].plot([r["eps_axial"] * 100 for r in rs], [r["eta"] for r in rs], label="%d kPa" % (p / 1e3))
        ax[1].plot([r["eps_axial"] * 100 for r in rs], [r["eps_vol"] * 100 for r in rs])
    for eta in ETAS[1:]:
        ax[0].axhline(eta, color="0.8", lw=0.6)
    ax[0].set_xlabel("axial strain (%)"); ax[0].set_ylabel("eta = q/p"); ax[0].legend()
    ax[1].set_xlabel("axial strain (%)"); ax[1].set_ylabel("volumetric strain (%) (compression +)")
    fig.suptitle("Fig. 2 analogue: intact sample, drained triaxial (N = %d)" % a.n)
    fig.tight_layout(); fig.savefig(os.path.join(out, "fig2_intact_triaxial.png"), dpi=120); plt.close(fig)

    # Extractions.
    table = []
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for k, crit in enumerate(["size", "size-load"]):
        for eta in ETAS:
            name = "erode_100kPa_%s_eta%.2f" % (crit, eta)
            if not os.path.exists(os.path.join(runs, name + ".json")):
                continue
            s = summ(name)
            rs = [r for r in load(name) if r["stage"] in ("hold", "extraction")]
            e0 = rs[0]["eps_vol"] if rs else 0.0
            line = axes[k].plot([r["fe"] * 100 for r in rs], [(r["eps_vol"] - e0) * 100 for r in rs],
                                "--" if s["failed"] else "-", label="eta %.2f" % eta)
            if not s["failed"] and rs:
                axes[k].plot([rs[-1]["fe"] * 100], [(rs[-1]["eps_vol"] - e0) * 100], "o", color=line[0].get_color())
            removed = read_csv(os.path.join(runs, name + "_removed.csv"))
            # Floating grains removed before the first loaded one: the fe of the first extraction
            # record (the first removal batch holds all of them), if the first removal was floating.
            extraction_rows = [r for r in rs if r["stage"] == "extraction"]
            floating = 0.0
            if removed and removed[0]["mp_normalised"] == 0.0 and extraction_rows:
                floating = extraction_rows[0]["fe"]
            table.append({"criterion": crit, "eta": eta, "eta_hold": s.get("eta_hold"),
                          "outcome": "failure" if s["failed"] else "stable", "fe_at_failure": s["fe_at_failure"],
                          "fe_final": s["fe_final"], "floating_fe_first": floating if crit == "size-load" else None,
                          "removed": s["removed"], "wall_seconds": s["wall_seconds"], "reason": s.get("failure_reason", "")})
        axes[k].set_title("(%s) %s criterion" % ("a" if k == 0 else "b", crit))
        axes[k].set_xlabel("extracted mass fe (%)")
    axes[0].set_ylabel("volumetric strain since extraction start (%)")
    axes[1].legend(fontsize=8)
    fig.suptitle("Fig. 3 analogue: extraction at constant stress (solid: stable, dashed: failure)")
    fig.tight_layout(); fig.savefig(os.path.join(out, "fig3_extraction_volumetric.png"), dpi=120); plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for k, crit in enumerate(["size", "size-load"]):
        name = "erode_100kPa_%s_eta0.00_removed" % crit
        if os.path.exists(os.path.join(runs, name + ".csv")):
            rs = read_csv(os.path.join(runs, name + ".csv"))
            axes[k].plot([r["fe"] * 100 for r in rs], [r["mp_normalised"] for r in rs], ".", ms=3)
        axes[k].set_title("%s criterion, eta = 0" % crit); axes[k].set_xlabel("fe (%)")
    axes[0].set_ylabel("m^p / mean m^p of candidates")
    fig.suptitle("Fig. 4 analogue: internal moment of each removed particle")
    fig.tight_layout(); fig.savefig(os.path.join(out, "fig4_removed_moment.png"), dpi=120); plt.close(fig)

    # Continued triaxials (Fig. 5) and degraded envelope (Fig. 6).
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot([r["eps_axial"] * 100 for r in tri], [r["eta"] for r in tri], "k", lw=2, label="intact")
    ax[1].plot([r["eps_axial"] * 100 for r in tri], [r["porosity"] for r in tri], "k", lw=2)
    for eta in ETAS:
        name = "erode_100kPa_size-load_eta%.2f" % eta
        if not os.path.exists(os.path.join(runs, name + ".csv")):
            continue
        rs = load(name)
        failed = summ(name)["failed"]
        ax[0].plot([r["eps_axial"] * 100 for r in rs], [r["eta"] for r in rs], "--" if failed else "-", lw=0.8,
                   label="eta %.2f" % eta)
        ax[1].plot([r["eps_axial"] * 100 for r in rs], [r["porosity"] for r in rs], "--" if failed else "-", lw=0.8)
    ax[0].set_xlabel("axial strain (%)"); ax[0].set_ylabel("eta"); ax[0].legend(fontsize=7)
    ax[1].set_xlabel("axial strain (%)"); ax[1].set_ylabel("porosity")
    fig.suptitle("Fig. 5 analogue: size-load extractions then continued triaxials")
    fig.tight_layout(); fig.savefig(os.path.join(out, "fig5_continued_triaxials.png"), dpi=120); plt.close(fig)

    degraded_points = []
    for p in PRESSURES:
        name = "erode_%dkPa_size-load_eta0.00" % (p / 1e3)
        if not os.path.exists(os.path.join(runs, name + ".csv")):
            continue
        rs = [r for r in load(name) if r["stage"] == "triaxial"]
        if rs:
            best = max(rs, key=lambda r: r["eta"])
            degraded_points.append((best["p"], best["q"]))
    phi_degraded = envelope(degraded_points)[0] if len(degraded_points) >= 2 else float("nan")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    import numpy as np
    for pts, colour, label, phi in [([(peaks[p]["p"], peaks[p]["q"]) for p in PRESSURES], "k", "intact", phi_intact),
                                    (degraded_points, "r", "degraded (fe = %.0f %%)" % (a.fe_max * 100), phi_degraded)]:
        for pp, qq in pts:
            s1, s3 = pp + 2 * qq / 3, pp - qq / 3
            c, r = 0.5 * (s1 + s3), 0.5 * (s1 - s3)
            t = np.linspace(0, np.pi, 100)
            ax.plot((c + r * np.cos(t)) / 1e3, r * np.sin(t) / 1e3, colour, lw=0.7)
        if pts and math.isfinite(phi):
            x = np.linspace(0, max(pp + 2 * qq / 3 for pp, qq in pts) / 1e3 * 1.05, 10)
            ax.plot(x, x * math.tan(math.radians(phi)), colour + "--", label="%s: phi = %.1f deg" % (label, phi))
    ax.set_xlabel("normal stress (kPa)"); ax.set_ylabel("shear stress (kPa)"); ax.set_aspect("equal"); ax.legend()
    ax.set_title("Fig. 6 analogue: Mohr-Coulomb envelopes (peak states)")
    fig.tight_layout(); fig.savefig(os.path.join(out, "fig6_mohr_coulomb.png"), dpi=120); plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    for eta in ETAS:
        name = "erode_100kPa_size-load_eta%.2f" % eta
        if os.path.exists(os.path.join(runs, name + ".csv")):
            rs = [r for r in load(name) if r["stage"] in ("hold", "extraction")]
            if rs:
                ax.plot([r["fe"] * 100 for r in rs], [(r["eps_axial"] - rs[0]["eps_axial"]) * 100 for r in rs],
                        "--" if summ(name)["failed"] else "-", label="eta %.2f" % eta)
    ax.set_xlabel("fe (%)"); ax.set_ylabel("axial strain since extraction start (%)"); ax.legend(fontsize=7)
    ax.set_title("Fig. 7 analogue: axial strain during size-load extraction")
    fig.tight_layout(); fig.savefig(os.path.join(out, "fig7_extraction_axial.png"), dpi=120); plt.close(fig)

    with open(os.path.join(out, "extractions.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        w.writeheader(); w.writerows(table)
    summary = {"n_particles": pack100["n_particles"], "porosity": pack100["porosity"],
               "coordination": pack100["coordination"], "mechanical_coordination": pack100["mechanical_coordination"],
               "phi_intact_deg": phi_intact, "phi_degraded_deg": phi_degraded, "eta_cs": eta_cs,
               "peak_eta_100kPa": peaks[100e3]["eta"], "campaign_wall_seconds": wall,
               "floating_fe_eta0_size_load": next((t["floating_fe_first"] for t in table
                                                   if t["criterion"] == "size-load" and t["eta"] == 0.0), None)}
    json.dump(summary, open(os.path.join(out, "summary.json"), "w"), indent=2)
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("| quantity | seed (10,000 spheres) | ours (%d spheres) |\n|---|---|---|\n" % summary["n_particles"])
        f.write("| porosity at 100 kPa | 0.387 | %.3f |\n" % summary["porosity"])
        f.write("| coordination z | 5.36 | %.2f (mechanical %.2f) |\n" % (summary["coordination"], summary["mechanical_coordination"]))
        f.write("| phi intact (peak envelope) | 24.2 deg | %.1f deg |\n" % phi_intact)
        f.write("| phi degraded (fe = 5 %%) | 20.8 deg | %.1f deg |\n" % phi_degraded)
        f.write("| eta_cs (intact, 100 kPa) | ~0.72 | %.2f |\n" % eta_cs)
        f.write("| floating grains, size-load, eta = 0 | ~2.2 %% | %.2f %% |\n" % (100 * (summary["floating_fe_eta0_size_load"] or 0)))
        f.write("\n| criterion | eta | outcome | fe at failure | fe reached | wall s |\n|---|---|---|---|---|---|\n")
        for t in table:
            f.write("| %s | %.2f | %s | %s | %.3f | %.0f |\n" % (t["criterion"], t["eta"], t["outcome"],
                    "%.3f" % t["fe_at_failure"] if t["fe_at_failure"] is not None else "-", t["fe_final"], t["wall_seconds"]))
        f.write("\nCampaign cost (sum of the runs' wall times, one thread each): %.0f s\n" % wall)
    print(open(os.path.join(out, "summary.md")).read())


if __name__ == "__main__":
    main()

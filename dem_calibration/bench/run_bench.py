#!/usr/bin/python3
"""Runs the benchmark stages and prints the tables (markdown) quoted in dem_calibration/README.md.

Stages: "yade"   - Yade's TriaxialTest and suffusion-dem on the same scene (Yade's grading r_mean (1 +- 0.3),
                   compaction friction 5 deg, 100 kPa, same inertial number), one thread each, REPEATS runs,
                   medians; 10,000 spheres for timing over a shorter strain.
        "threads" - suffusion-dem 1 vs 2 threads, 10,000 spheres, triaxial phase.
        "error"  - speed against error: time-step fraction, inertial number, damping, particle count.
        "calibration" - suffusion-calibrate on the 10,000-sphere campaign's intact triaxials (50/100/200 kPa)
                   from the seed's card: wall time and residuals against the points per curve and the
                   contact-plane rule, and each fitted card's erosion verdicts against the DEM's
                   extractions (verification.py) beside the committed card's.
"""
import argparse
import csv
import json
import resource
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
DEFAULT_RULE = "bazant-oh-37"


def sh(cmd, log, env=None):
    with open(log, "w") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT, env=env)
    if rc != 0:
        raise RuntimeError("%s failed (%d), see %s" % (" ".join(cmd), rc, log))


def load(path):
    return json.load(open(path))


def late_eta(csv_path, from_strain):
    rows = [r for r in csv.DictReader(open(csv_path)) if r.get("stage", "triaxial") in ("triaxial", "final")]
    late = [float(r["eta"]) for r in rows if float(r["eps_axial"]) >= from_strain]
    peak = max(float(r["eta"]) for r in rows)
    return peak, (sum(late) / len(late) if late else float("nan"))


def phi(eta):
    import math
    return math.degrees(math.asin(3 * eta / (6 + eta)))


class Bench:
    def __init__(self, a):
        self.a = a
        self.exe = os.path.join(a.bin, "suffusion-dem")
        os.makedirs(a.out, exist_ok=True)

    def path(self, name):
        return os.path.join(self.a.out, name)

    def pack(self, name, n, extra, threads=1, vtk=None):
        out = self.path(name + ".pack")
        if not os.path.exists(out):
            sh([self.exe, "pack", "--n", str(n), "--seed", "1", "--out", out, "--summary", self.path(name + "_pack.json"),
                "--threads", str(threads), "--no-progress"] + extra + (["--vtk", vtk] if vtk else []),
               self.path(name + "_pack.log"))
        return out

    def spheres_file(self, vtk):
        """The last snapshot of a pack as Yade's import format, one sphere "x y z r" a line."""
        last = sorted(f for f in os.listdir(vtk) if f.endswith(".vtu"))[-1]
        text = open(os.path.join(vtk, last)).read()

        def array(after):  # the values of the first DataArray after the marker
            start = text.index(">", text.index("<DataArray", text.index(after))) + 1
            return text[start:text.index("</DataArray>", start)].split()
        points = [float(x) for x in array("<Points>")]
        radii = [float(x) for x in array("<PointData")]
        out = os.path.join(vtk, "spheres.txt")
        with open(out, "w") as f:
            for k, r in enumerate(radii):
                f.write("%.12g %.12g %.12g %.12g\n" % (points[3 * k], points[3 * k + 1], points[3 * k + 2], r))
        return out

    def triaxial(self, name, pack, strain, inertial, threads=1, extra=()):
        if os.path.exists(self.path(name + ".json")) and not self.a.force:
            return load(self.path(name + ".json"))
        cpu = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
        sh([self.exe, "triaxial", "--in", pack, "--p3", "1e5", "--axial-strain", str(strain), "--inertial-number",
            str(inertial), "--out", self.path(name + ".csv"), "--summary", self.path(name + ".json"),
            "--threads", str(threads), "--no-progress"] + list(extra), self.path(name + ".log"))
        summary = load(self.path(name + ".json"))
        # CPU time of the whole run (reading the pack is a fraction of a per cent of it), as Yade's.
        summary["cpu_us_per_particle_step"] = ((resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - cpu) * 1e6 /
                                               (summary["steps"] * summary["n_particles"]))
        json.dump(summary, open(self.path(name + ".json"), "w"), indent=2)
        return summary

    def yade(self, name, n, strain, seconds=3000, spheres="", strain_rate=0.1):
        if os.path.exists(self.path(name + ".json")) and not self.a.force:
            return load(self.path(name + ".json"))
        env = dict(os.environ, BENCH_N=str(n), BENCH_OUT=self.path(name + ".csv"), BENCH_STRAIN=str(strain),
                   BENCH_SECONDS=str(seconds), BENCH_IMPORT=spheres, BENCH_STRAIN_RATE=str(strain_rate))
        t0 = time.time()
        sh(["yade", "-j1", "-x", "-n", os.path.join(HERE, "yade_triaxial.py")], self.path(name + ".log"), env)
        s = load(self.path(name + ".json"))
        s["total_seconds"] = time.time() - t0
        return s

    # ---------------------------------------------------------------------------------------------
    def stage_yade(self):
        a = self.a
        rows = []
        sizes = [(n, 0.25 if n <= 2000 else a.strain_10k) for n in a.yade_sizes]
        for n, strain in sizes:
            ys, ours = [], []
            grading = ["--radius-mean", "0.5e-3", "--radius-spread", "0.3", "--compaction-friction", "5"]
            # TriaxialTest's internal compaction of 10,000 spheres did not converge (45 min, mean stress
            # swinging 50-150 kPa): at these sizes both codes shear our pack, Yade's walls closing on it.
            imported = n in a.yade_import_sizes
            vtk = self.path("ours_yadegrading_%d_vtk" % n) if imported else None
            pack = self.pack("ours_yadegrading_%d" % n, n, grading, vtk=vtk)
            spheres, strain_rate = "", 0.1
            if imported:
                spheres = self.spheres_file(vtk)
                diameter = 2 * statistics.mean(float(line.split()[3]) for line in open(spheres))
                strain_rate = a.yade_import_inertial / (diameter * (2600 / 1e5) ** 0.5)
            for k in range(a.repeats if n == 2000 else 1):
                ys.append(self.yade("yade_%d_run%d" % (n, k), n, strain, spheres=spheres, strain_rate=strain_rate))
            y = ys[0]
            inertial = y["strain_rate"] * y["mean_diameter"] * (2600 / 1e5) ** 0.5
            for k in range(a.repeats if n == 2000 else 1):
                ours.append(self.triaxial("ours_%d_run%d" % (n, k), pack, strain, inertial))
            op = load(self.path("ours_yadegrading_%d_pack.json" % n))
            y_peak, y_late = late_eta(self.path("yade_%d_run0.csv" % n), strain - 0.05)
            o_peak, o_late = late_eta(self.path("ours_%d_run0.csv" % n), strain - 0.05)
            rows.append({"n": n, "strain": strain, "inertial": inertial, "yade_sample": "ours" if imported else "own",
                         "yade_us": statistics.median(s["us_per_particle_step"] for s in ys),
                         "ours_us": statistics.median(s["us_per_particle_step"] for s in ours),
                         "yade_runs": [s["us_per_particle_step"] for s in ys],
                         "yade_cpu_us": statistics.median(s.get("cpu_us_per_particle_step", float("nan")) for s in ys),
                         "ours_cpu_us": statistics.median(s.get("cpu_us_per_particle_step", float("nan")) for s in ours),
                         "ours_runs": [s["us_per_particle_step"] for s in ours],
                         "yade_steps": y["triaxial_steps"], "ours_steps": ours[0]["steps"],
                         "yade_seconds": statistics.median(s["triaxial_seconds"] for s in ys),
                         "ours_seconds": statistics.median(s["wall_seconds"] for s in ours),
                         "yade_compaction_seconds": y["compaction_seconds"],
                         "ours_pack_seconds": op["wall_seconds"],
                         "yade_porosity": y["porosity"], "ours_porosity": op["porosity"],
                         "yade_z": y["coordination"], "ours_z": op["coordination"],
                         "yade_peak_phi": phi(y_peak), "ours_peak_phi": phi(o_peak),
                         "yade_late_phi": phi(y_late), "ours_late_phi": phi(o_late)})
        # Rows of sizes not run this time are kept, so that sizes can be (re)run one at a time.
        p = self.path("yade_comparison.json")
        kept = [r for r in (load(p) if os.path.exists(p) else []) if r["n"] not in [row["n"] for row in rows]]
        json.dump(sorted(kept + rows, key=lambda r: r["n"]), open(p, "w"), indent=2)

    def stage_threads(self):
        a = self.a
        n = a.threads_n
        pack = self.pack("ours_yadegrading_%d" % n, n, ["--radius-mean", "0.5e-3", "--radius-spread", "0.3",
                                                        "--compaction-friction", "5"])
        rows = []
        for threads in (1, 2):
            runs = [self.triaxial("threads_n%d_%d_run%d" % (n, threads, k), pack, a.strain_threads, 1e-3, threads)
                    for k in range(a.repeats)]
            rows.append({"n": n, "strain": a.strain_threads, "threads": threads, "us": statistics.median(r["us_per_particle_step"] for r in runs),
                         "runs": [r["us_per_particle_step"] for r in runs],
                         "final_eta": runs[0]["final_eta"]})
        json.dump(rows, open(self.path("threads.json"), "w"), indent=2)

    def stage_error(self):
        a = self.a
        base = {"dt": 0.3, "inertial": 1e-3, "damping": 0.2, "n": 2000}
        cases = [dict(base)]
        cases += [dict(base, dt=v) for v in (0.15, 0.45)]
        cases += [dict(base, inertial=v) for v in a.inertial_numbers]
        cases += [dict(base, damping=v) for v in (0.05, 0.4)]
        cases += [dict(base, n=v) for v in a.sizes]
        rows = []
        for c in cases:
            name = "error_n%d_dt%g_I%g_d%g" % (c["n"], c["dt"], c["inertial"], c["damping"])
            pack_name = "error_pack_n%d_dt%g_d%g" % (c["n"], c["dt"], c["damping"])
            # Packs are not committed (results/.gitignore): a case whose run is there needs none.
            pack = self.path(pack_name + ".pack")
            if a.force or not os.path.exists(self.path(name + ".json")):
                pack = self.pack(pack_name, c["n"], ["--compaction-friction", "0", "--dt-fraction", str(c["dt"]),
                                                     "--damping", str(c["damping"])])
            pj = load(self.path(pack_name + "_pack.json"))
            s = self.triaxial(name, pack, 0.25, c["inertial"])
            peak, late = late_eta(self.path(name + ".csv"), 0.20)
            rows.append(dict(c, porosity=pj["porosity"], peak_phi=phi(peak), late_phi=phi(late),
                             seconds=s["wall_seconds"] + pj["wall_seconds"], triaxial_seconds=s["wall_seconds"],
                             steps=s["steps"], us=s["us_per_particle_step"]))
            json.dump(rows, open(self.path("speed_error.json"), "w"), indent=2)

    def stage_calibration(self):
        """The fit with each points-per-curve count (default rule) and each other contact-plane rule
        (at --calibration-rule-points); a row whose report exists is read, not refitted (--force)."""
        a = self.a
        runs = os.path.join(SOURCE, "dem_calibration", "results", "campaign_10000", "runs")
        files = ",".join(os.path.join(runs, "triaxial_intact_%dkPa.csv" % p) for p in (100, 50, 200))
        card = os.path.join(SOURCE, "material", "cards", "seed_table2.json")
        grid = [(DEFAULT_RULE, points) for points in a.calibration_points]
        grid += [(rule, a.calibration_rule_points) for rule in a.calibration_rules if rule != DEFAULT_RULE]
        previous = load(self.path("calibration.json")) if os.path.exists(self.path("calibration.json")) else []
        rows = []
        for rule, points in grid:
            known = [r for r in previous if r.get("rule", DEFAULT_RULE) == rule and r["points"] == points]
            if known and not a.force:
                rows.append(dict(known[0], rule=rule))
                if "card" not in rows[-1]:
                    rows[-1]["card"] = self.card_of_fit(known[0]["fitted"])
                continue
            report = self.path("calibration_points%d" % points + ("" if rule == DEFAULT_RULE else "_" + rule))
            if a.force or not os.path.exists(os.path.join(report, "report.json")):
                sh([os.path.join(a.bin, "suffusion-calibrate"), "--triaxial", files, "--start", card,
                    "--fix", "branch_length=0.001253", "--fix", "planes=" + rule, "--grading-cube-ratio", "1.2583",
                    "--points", str(points), "--step-strain", "5e-4", "--max-iterations", str(a.calibration_iterations),
                    "--threads", "2", "--out", os.path.join(report, "card.json"), "--report", report, "--no-figure"],
                   report + ".log")
            r = load(os.path.join(report, "report.json"))
            tests = r["tests"]
            rows.append({"rule": rule, "points": points, "wall_seconds": r["wall_seconds"],
                         "iterations": r["iterations"], "law_runs": r["law_runs"], "cost": r["cost"],
                         "rms_eta": max(t["rms_eta"] for t in tests), "rms_eps_vol": max(t["rms_eps_vol"] for t in tests),
                         "fitted": {k: v["value"] for k, v in r["fitted"].items()}, "card": r["card"]})
            json.dump(rows, open(self.path("calibration.json"), "w"), indent=2)
        self.calibration_verdicts(rows)

    @staticmethod
    def card_of_fit(fitted):
        """The card of a row written before rows kept their card: the committed fit's card with the
        row's fitted keys (phi_0 tied to phi_mu). Exact: every other key comes from the same data
        and --fix options in every row."""
        card = load(os.path.join(SOURCE, "material", "cards", "dem_calibrated.json"))
        card.update(fitted)
        card["phi_0_deg"] = card["phi_mu_deg"]
        return card

    def calibration_verdicts(self, rows):
        """Each fitted card's law against the DEM's extractions (verification.py): its verdict and fe
        at failure per eta, and how many verdicts differ from the committed card's."""
        reference = {}
        with open(os.path.join(SOURCE, "dem_calibration", "results", "verification.csv")) as f:
            for r in csv.DictReader(f):
                reference[float(r["eta"])] = (r["ch_failed"] == "true", r["ch_fe_at_failure"])
        for row in rows:
            tag = "calibration_verdicts_%s_points%d" % (row["rule"], row["points"])
            card = self.path(tag + "_card.json")
            json.dump(row["card"], open(card, "w"), indent=1)
            table = self.path(tag + ".csv")
            # The law's runs and the figures are the verification's business; the table is the result.
            scratch = tempfile.mkdtemp(prefix="suffusion-bench-verdicts-")
            sh([sys.executable, os.path.join(SOURCE, "dem_calibration", "campaign", "verification.py"), "--bin", self.a.bin,
                "--campaign", os.path.join(SOURCE, "dem_calibration", "results", "campaign_10000"), "--card", card,
                "--out", table, "--figures", os.path.join(scratch, "figures"), "--scratch", os.path.join(scratch, "runs")],
               self.path(tag + ".log"))
            shutil.rmtree(scratch)
            verdicts = {}
            with open(table) as f:
                for r in csv.DictReader(f):
                    verdicts[float(r["eta"])] = (r["ch_failed"] == "true", r["ch_fe_at_failure"])
            row["verdicts"] = {"%.2f" % eta: (float(fe) if failed else None) for eta, (failed, fe) in sorted(verdicts.items())}
            row["verdicts_changed"] = sum(verdicts[eta][0] != reference[eta][0] for eta in verdicts)
            row["fe_shift_max"] = max([abs(float(verdicts[eta][1]) - float(reference[eta][1])) for eta in verdicts
                                       if verdicts[eta][0] and reference[eta][0]] or [0.0])
        json.dump(rows, open(self.path("calibration.json"), "w"), indent=2)

    # ---------------------------------------------------------------------------------------------
    def tables(self):
        out = []
        p = self.path("yade_comparison.json")
        if os.path.exists(p):
            rows = load(p)
            out.append("### suffusion-dem vs Yade 2023.02a (TriaxialTest), one thread each, triaxial phase\n")
            out.append("| N | Yade's sample | strain | I | Yade us/particle-step | ours us/particle-step | speed-up | Yade steps | ours steps | Yade s | ours s | wall-time ratio |")
            out.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
            for r in rows:
                out.append("| %d | %s | %.2f | %.2g | %.3f | %.3f | %.1fx | %d | %d | %.0f | %.0f | %.1fx |" % (
                    r["n"], {"ours": "our pack", "own": "its own"}[r.get("yade_sample", "own")], r["strain"],
                    r["inertial"], r["yade_us"], r["ours_us"], r["yade_us"] / r["ours_us"],
                    r["yade_steps"], r["ours_steps"], r["yade_seconds"], r["ours_seconds"],
                    r["yade_seconds"] / r["ours_seconds"]))
            out.append("\nRuns (us/particle-step): " + "; ".join(
                "N=%d Yade %s, ours %s" % (r["n"], ["%.3f" % x for x in r["yade_runs"]], ["%.3f" % x for x in r["ours_runs"]])
                for r in rows))
            cpu = [r for r in rows if r.get("yade_cpu_us", float("nan")) == r.get("yade_cpu_us")]
            if cpu:
                out.append("\nCPU time per particle-step (less disturbed by other processes on a shared machine):\n")
                out.append("| N | Yade CPU us/particle-step | ours CPU us/particle-step | speed-up |\n|---|---|---|---|")
                for r in cpu:
                    out.append("| %d | %.3f | %.3f | %.1fx |" % (r["n"], r["yade_cpu_us"], r["ours_cpu_us"],
                                                              r["yade_cpu_us"] / r["ours_cpu_us"]))
            out.append("\n| N | | porosity | z | peak phi (deg) | late phi (deg, last 5 % strain) |\n|---|---|---|---|---|---|")
            for r in rows:
                for who in ("yade", "ours"):
                    out.append("| %d | %s | %.3f | %.2f | %.1f | %.1f |" % (r["n"], who, r[who + "_porosity"], r[who + "_z"],
                                                                           r[who + "_peak_phi"], r[who + "_late_phi"]))
        p = self.path("threads.json")
        if os.path.exists(p):
            rows = load(p)
            out.append("\n### Threads (triaxial phase, %d spheres, %.0f %% axial strain)\n\n| threads | us/particle-step (median) | runs | speed-up |\n|---|---|---|---|" % (rows[0]["n"], 100 * rows[0].get("strain", self.a.strain_threads)))
            for r in rows:
                out.append("| %d | %.3f | %s | %.2fx |" % (r["threads"], r["us"], ", ".join("%.3f" % x for x in r["runs"]),
                                                            rows[0]["us"] / r["us"]))
        p = self.path("speed_error.json")
        if os.path.exists(p):
            rows = load(p)
            b = rows[0]
            out.append("\n### Speed against error (triaxial at 100 kPa to 25 %, one thread; change vs the first row)\n")
            out.append("| N | dt fraction | I | damping | porosity | peak phi | late phi (20-25 %) | d peak | d late | d porosity | wall s (pack + triaxial) | us/particle-step |")
            out.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
            for r in rows:
                out.append("| %d | %.2f | %.0e | %.2f | %.4f | %.2f | %.2f | %+.2f | %+.2f | %+.4f | %.0f | %.3f |" % (
                    r["n"], r["dt"], r["inertial"], r["damping"], r["porosity"], r["peak_phi"], r["late_phi"],
                    r["peak_phi"] - b["peak_phi"], r["late_phi"] - b["late_phi"], r["porosity"] - b["porosity"],
                    r["seconds"], r["us"]))
        p = self.path("calibration.json")
        if os.path.exists(p):
            rows = load(p)
            out.append("\n### Calibration against points per curve and contact-plane rule (10,000-sphere intact triaxials, "
                       "seed card start, 2 threads)\n")
            out.append("| rule | points per curve | wall s | iterations | law runs | largest rms eta | largest rms eps_v | "
                       "e_ref | lambda | phi_mu | m | kp/kn |")
            out.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
            for r in rows:
                f = r["fitted"]
                out.append("| %s | %d | %.0f | %d | %d | %.4f | %.5f | %.3f | %.4f | %.2f | %.2f | %.3g |" % (
                    r.get("rule", DEFAULT_RULE).replace("bazant-oh-", "2x"), r["points"], r["wall_seconds"],
                    r["iterations"], r["law_runs"], r["rms_eta"], r["rms_eps_vol"],
                    f["e_ref"], f["lambda"], f["phi_mu_deg"], f["m"], f["kp_over_kn"]))
            verdicts = [r for r in rows if "verdicts" in r]
            if verdicts:
                etas = list(verdicts[0]["verdicts"].keys())
                out.append("\nThe fitted card's law against the DEM's extractions (verification.py): fe at failure "
                           "per eta (- stable), verdicts that differ from the committed card's, largest shift of fe at "
                           "failure\n")
                out.append("| rule | points | " + " | ".join("eta %s" % e for e in etas) + " | verdicts changed | fe shift |")
                out.append("|---|---|" + "---|" * len(etas) + "---|---|")
                for r in verdicts:
                    cells = ["-" if r["verdicts"][e] is None else "%.2f %%" % (100 * r["verdicts"][e]) for e in etas]
                    out.append("| %s | %d | %s | %d | %.2f %% |" % (r["rule"].replace("bazant-oh-", "2x"), r["points"],
                                                                  " | ".join(cells), r["verdicts_changed"],
                                                                  100 * r["fe_shift_max"]))
        text = "\n".join(out) + "\n"
        open(self.path("tables.md"), "w").write(text)
        print(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--out", default="dem_calibration/results/bench")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--strain-10k", type=float, default=0.02, help="axial strain of the 10,000-sphere timing runs")
    ap.add_argument("--strain-threads", type=float, default=0.01)
    ap.add_argument("--threads-n", type=int, default=10000, help="particle count of the threads stage")
    ap.add_argument("--force", action="store_true", help="rerun runs whose summary exists")
    ap.add_argument("--yade-sizes", type=lambda t: [int(x) for x in t.split(",")], default=[2000, 10000])
    ap.add_argument("--yade-import-sizes", type=lambda t: [int(x) for x in t.split(",")], default=[10000],
                    help="sizes at which Yade shears our pack instead of compacting its own")
    ap.add_argument("--yade-import-inertial", type=float, default=1.287e-3,
                    help="inertial number of those runs (the 2,000-sphere comparison's, from Yade's own scene)")
    ap.add_argument("--sizes", type=lambda t: [int(x) for x in t.split(",")], default=[1000, 5000, 10000],
                    help="particle counts of the speed-vs-error stage (besides 2000)")
    ap.add_argument("--inertial-numbers", type=lambda t: [float(x) for x in t.split(",")], default=[3e-4, 3e-3, 1e-2])
    ap.add_argument("--calibration-points", type=lambda t: [int(x) for x in t.split(",")], default=[10, 25, 50],
                    help="points per curve of the calibration stage")
    ap.add_argument("--calibration-iterations", type=int, default=8, help="optimizer iterations of the calibration stage")
    ap.add_argument("--calibration-rules", type=lambda t: t.split(","), default=[DEFAULT_RULE],
                    help="contact-plane rules of the calibration stage besides the default (bazant-oh-21,bazant-oh-33)")
    ap.add_argument("--calibration-rule-points", type=int, default=25, help="points per curve of the rule rows")
    ap.add_argument("stages", nargs="*", default=["yade", "threads", "error"])
    a = ap.parse_args()
    b = Bench(a)
    for s in a.stages:
        if s != "tables":
            getattr(b, "stage_" + s)()
        b.tables()
    if not a.stages:
        b.tables()


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""The whole DEM-to-law chain on a reduced sample, with the real executables and scripts, so that it
cannot rot: pack (300 spheres at 50/100/200 kPa) -> drained triaxials to 4 % -> extractions to 1 %
at eta = 0 and 0.86 under both criteria (run_campaign.py) -> suffusion-calibrate on the three
triaxials (2x21 planes, 8 points per curve, 2 iterations) -> verification.py with the fitted card.

What is checked is what must hold whatever a 300-sphere sample does, not its numbers: every stage
exits 0; the campaign's table has a row per criterion and eta; the card is a card (suffusion-point
runs a triaxial with it) and its fitted keys are finite and inside their bounds; the report has
its keys and fit.png, the fit lowered the cost; the verification table has its columns, finite numbers, verdicts true/false,
an fe at failure exactly where a model failed, the seven figures' three PNGs.

Usage: reduced_pipeline.py SOURCE_DIR BIN_DIR SCRATCH_DIR
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time

PRESSURES_KPA = [50, 100, 200]
ETAS = ["0", "0.86"]
VERIFICATION_COLUMNS = ["eta", "dem_failed", "dem_fe_at_failure", "ch_failed", "ch_fe_at_failure", "criterion",
                        "dem_fe_final", "dem_eps_axial_extraction", "dem_eps_vol_extraction",
                        "ch_eps_axial_erosion", "ch_eps_vol_erosion",
                        "ch2_failed", "ch2_fe_at_failure", "ch2_eps_axial_erosion", "ch2_eps_vol_erosion"]


def stage(name, command):
    start = time.time()
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.exit("%s failed (exit %d): %s\n%s" % (name, result.returncode, " ".join(command), result.stdout[-3000:]))
    print("%-12s %5.1f s" % (name, time.time() - start), flush=True)


def require(condition, message):
    if not condition:
        sys.exit("reduced pipeline: " + message)


def finite(text, where):
    try:
        value = float(text)
    except ValueError:
        sys.exit("reduced pipeline: %s: %r is not a number" % (where, text))
    require(math.isfinite(value), "%s: %r is not finite" % (where, text))
    return value


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def main(source, binaries, scratch):
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    python = sys.executable
    campaign = os.path.join(scratch, "campaign")
    stage("campaign", [python, os.path.join(source, "dem_calibration/campaign/run_campaign.py"), "--bin", binaries,
                       "--n", "300", "--out", campaign, "--jobs", "2", "--axial-strain", "0.04", "--fe-max", "0.01",
                       "--batch-fe", "0.0025", "--budget", "20000", "--etas", ",".join(ETAS),
                       "--continue-etas", "0"])
    extractions = read_csv(os.path.join(campaign, "extractions.csv"))
    require(sorted((r["criterion"], float(r["eta"])) for r in extractions) ==
            sorted((c, float(e)) for c in ("size", "size-load") for e in ETAS),
            "extractions.csv: expected one row per criterion and eta, got %s" % extractions)

    card = os.path.join(scratch, "card.json")
    report = os.path.join(scratch, "calibration")
    triaxials = [os.path.join(campaign, "runs", "triaxial_intact_%dkPa.csv" % p) for p in [100, 50, 200]]
    stage("calibrate", [os.path.join(binaries, "suffusion-calibrate"), "--triaxial", ",".join(triaxials),
                        "--fix", "planes=bazant-oh-21", "--points", "8", "--max-iterations", "2",
                        "--out", card, "--report", report])
    with open(os.path.join(report, "report.json")) as handle:
        fit = json.load(handle)
    for key in ("fitted", "correlation", "tests", "cost", "wall_seconds", "warnings", "card"):
        require(key in fit, "report.json lacks %r" % key)
    require(len(fit["tests"]) == 3, "report.json: %d tests, expected 3" % len(fit["tests"]))
    require(fit["cost"] <= fit["initial_cost"], "the fit raised the cost: %g -> %g" % (fit["initial_cost"], fit["cost"]))
    for key, entry in fit["fitted"].items():
        value = finite(repr(entry["value"]), "report.json fitted %s" % key)
        require(entry["lower"] <= value <= entry["upper"], "fitted %s = %g outside its bounds" % (key, value))
    require(os.path.getsize(os.path.join(report, "fit.png")) > 0, "fit.png is empty")
    stage("card loads", [os.path.join(binaries, "suffusion-point"), "--card", card, "--test", "drained-triaxial",
                         "--axial-strain", "0.01", "--steps", "20", "--out", os.path.join(scratch, "card_check.csv")])

    table = os.path.join(scratch, "verification.csv")
    figures = os.path.join(scratch, "verification")
    stage("verification", [python, os.path.join(source, "dem_calibration/campaign/verification.py"), "--bin", binaries,
                           "--campaign", campaign, "--card", card,
                           "--compare-card", os.path.join(source, "material/cards/seed_table2.json"),
                           "--out", table, "--figures", figures, "--scratch", os.path.join(scratch, "law_runs")])
    rows = read_csv(table)
    require(len(rows) == len(extractions), "verification.csv: %d rows, expected %d" % (len(rows), len(extractions)))
    require(list(rows[0].keys()) == VERIFICATION_COLUMNS, "verification.csv columns: %s" % list(rows[0].keys()))
    for number, row in enumerate(rows, start=2):
        for model in ("dem", "ch", "ch2"):
            verdict = row[model + "_failed"]
            require(verdict in ("true", "false"), "row %d: %s_failed = %r" % (number, model, verdict))
            fe = row[model + "_fe_at_failure"]
            require((fe != "") == (verdict == "true"), "row %d: %s fe at failure %r with failed %s" %
                    (number, model, fe, verdict))
            if fe:
                require(0 <= finite(fe, "row %d %s_fe_at_failure" % (number, model)) <= 0.0101,
                        "row %d: %s fe at failure %s beyond the extraction" % (number, model, fe))
        for column in VERIFICATION_COLUMNS:
            if column.endswith("_failed") or column == "criterion" or "fe_at_failure" in column:
                continue
            if row[column] != "":
                finite(row[column], "row %d %s" % (number, column))
        # A stable sample has strains; eta = 0 never fails in either model on a dense sample.
        if float(row["eta"]) == 0:
            require(row["dem_failed"] == "false" and row["ch_failed"] == "false",
                    "row %d: a failure at eta = 0" % number)
            for column in ("dem_eps_axial_extraction", "ch_eps_axial_erosion"):
                require(row[column] != "", "row %d: %s missing for a stable sample" % (number, column))
    for name in ("fig7_extraction_axial.png", "fig7_summary_against_eta.png", "fig8_extraction_then_triaxial.png"):
        require(os.path.getsize(os.path.join(figures, name)) > 0, "%s is empty" % name)
    print("reduced pipeline: %d verification rows, card %s" % (len(rows), card))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])

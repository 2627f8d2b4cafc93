#!/usr/bin/python3
"""The committed verification table (dem_calibration/results/verification.csv) is what its script
gives today: the script is run into a scratch folder with the committed campaign and cards, and the
two tables must agree cell by cell (booleans and empty cells exactly, numbers to 1e-6 relative).
A change of the law that moves the erosion verdicts or strains makes the committed table stale, and
this test says which cell.

Usage: check_verification_table.py SOURCE_DIR BIN_DIR SCRATCH_DIR
"""
import csv
import os
import subprocess
import sys


def read(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def same(a, b):
    if a == b:
        return True
    try:
        x, y = float(a), float(b)
    except ValueError:
        return False
    return abs(x - y) <= 1e-6 * max(abs(x), abs(y)) + 1e-12


def main(source, binaries, scratch):
    os.makedirs(scratch, exist_ok=True)
    fresh = os.path.join(scratch, "verification.csv")
    subprocess.run([sys.executable, os.path.join(source, "dem_calibration/campaign/verification.py"),
                    "--bin", binaries,
                    "--campaign", os.path.join(source, "dem_calibration/results/campaign_10000"),
                    "--card", os.path.join(source, "material/cards/dem_calibrated.json"),
                    "--compare-card", os.path.join(source, "material/cards/seed_table2.json"),
                    "--out", fresh, "--figures", os.path.join(scratch, "figures"),
                    "--scratch", os.path.join(scratch, "runs")],
                   check=True, stdout=subprocess.DEVNULL)
    committed = read(os.path.join(source, "dem_calibration/results/verification.csv"))
    regenerated = read(fresh)
    if len(committed) != len(regenerated) or (committed and committed[0].keys() != regenerated[0].keys()):
        sys.exit("verification.csv: the committed table and the regenerated one differ in rows or columns")
    differences = [f"row {i + 2}, {key}: committed {row[key]!r}, regenerated {new[key]!r}"
                   for i, (row, new) in enumerate(zip(committed, regenerated)) for key in row
                   if not same(row[key], new[key])]
    if differences:
        sys.exit("verification.csv is stale (rerun the command in dem_calibration/README.md):\n" + "\n".join(differences))
    print(f"verification.csv: {len(committed)} rows reproduced")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])

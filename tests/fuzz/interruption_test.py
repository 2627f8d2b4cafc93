#!/usr/bin/python3
"""SIGINT and SIGTERM in the middle of a long run: every tool exits 130 or 143 at once, leaves no
*.partial file, and each of its outputs is either absent or complete.

    interruption_test.py --bin DIR --source DIR --work DIR [--fe]

The runs: a DEM triaxial (a campaign step), a calibration fit, a material-point erosion and, with
--fe, an FE erosion stage. Each is interrupted after it has run for a moment, long before its end.
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

SETTLE_SECONDS = 1.5  # long enough for the run to be under way, far shorter than any of the runs
EXIT_WITHIN_SECONDS = 10


def complete(path):
    """Whether an output that exists is whole: JSON parses, CSV rows are as wide as the header,
    VTK XML is closed."""
    with open(path, "rb") as binary:
        data = binary.read()
    if path.endswith(".json"):
        try:
            json.loads(data)
            return True
        except ValueError:
            return False
    if path.endswith(".csv"):
        lines = [line for line in data.decode(errors="replace").splitlines() if line and not line.startswith("#")]
        return bool(lines) and data.endswith(b"\n") and len({line.count(",") for line in lines}) == 1
    if path.endswith(".vtu") or path.endswith(".pvtu"):
        return data.rstrip().endswith(b"</VTKFile>")
    return True


def interrupt(name, command, directory, outputs, signal_number, failures, started=None):
    """Runs `command`, waits until `started` exists (when given) and SETTLE_SECONDS more, signals."""
    os.makedirs(directory, exist_ok=True)
    process = subprocess.Popen(command, cwd=directory, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               env=dict(os.environ, OMP_NUM_THREADS="1"))
    deadline = time.monotonic() + 60
    while started and not os.path.exists(started) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(SETTLE_SECONDS)
    if process.poll() is not None:
        failures.append("%s: ended (exit %d) before it could be interrupted: %s" %
                        (name, process.returncode, process.stderr.read().decode(errors="replace")[-300:]))
        return
    process.send_signal(signal_number)
    try:
        process.wait(timeout=EXIT_WITHIN_SECONDS)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        failures.append("%s: still running %d s after %s" % (name, EXIT_WITHIN_SECONDS, signal_number.name))
        return
    expected = 128 + signal_number
    if process.returncode != expected:
        failures.append("%s: exit %d after %s, not %d" % (name, process.returncode, signal_number.name, expected))
    for root, _, names in os.walk(directory):
        for file in names:
            path = os.path.join(root, file)
            if ".partial" in file:
                failures.append("%s: left %s" % (name, path))
            elif path in outputs or os.path.dirname(path) in outputs:
                if not complete(path):
                    failures.append("%s: %s exists but is not complete" % (name, path))
    print("%s, %s: exit %d" % (name, signal_number.name, process.returncode))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--fe", action="store_true", help="also interrupt an FE stage")
    a = parser.parse_args()
    if os.path.isdir(a.work):
        shutil.rmtree(a.work)
    os.makedirs(a.work)
    failures = []
    tool = lambda name: os.path.join(a.bin, name)
    card = os.path.join(a.source, "material", "cards", "seed_table2.json")

    pack = os.path.join(a.work, "sample.pack")
    subprocess.run([tool("suffusion-dem"), "pack", "--n", "50", "--out", pack], check=True, capture_output=True)
    curve = os.path.join(a.work, "triaxial.csv")
    subprocess.run([tool("suffusion-point"), "--card", card, "--test", "drained-triaxial", "--axial-strain", "0.05",
                    "--steps", "100", "--out", curve], check=True, capture_output=True)

    # The test column's erosion in 1000 steps instead of 4: a stage that lasts.
    with open(os.path.join(a.source, "tests", "fe_app", "scenes", "column_erosion.prm")) as text:
        column = text.read()
    scene = os.path.join(a.work, "column_erosion.prm")
    with open(scene, "w") as text:
        text.write(column.replace("material/cards/", os.path.join(a.source, "material", "cards") + "/") +
                   "subsection Erosion\n  set First step = 1e-3\n  set Maximum step = 1e-3\nend\n")

    for signal_number in (signal.SIGINT, signal.SIGTERM):
        tag = signal_number.name.lower()
        directory = os.path.join(a.work, "dem_" + tag)
        outputs = [os.path.join(directory, name) for name in ("t.csv", "t.json", "final.pack")]
        interrupt("suffusion-dem triaxial", [tool("suffusion-dem"), "triaxial", "--in", pack, "--axial-strain", "0.9",
                                             "--out", outputs[0], "--summary", outputs[1], "--save", outputs[2]],
                  directory, outputs, signal_number, failures)
        directory = os.path.join(a.work, "calibrate_" + tag)
        outputs = [os.path.join(directory, "card.json"), os.path.join(directory, "report")]
        interrupt("suffusion-calibrate", [tool("suffusion-calibrate"), "--triaxial", curve, "--out", outputs[0],
                                          "--report", outputs[1], "--no-figure", "--step-strain", "1e-5"],
                  directory, outputs, signal_number, failures)
        directory = os.path.join(a.work, "point_" + tag)
        outputs = [os.path.join(directory, "e.csv"), os.path.join(directory, "e.json")]
        interrupt("suffusion-point erosion", [tool("suffusion-point"), "--card", card, "--test", "erosion",
                                              "--eta", "0.5", "--steps", "2000000", "--out", outputs[0],
                                              "--summary", outputs[1]],
                  directory, outputs, signal_number, failures)
        if a.fe:
            directory = os.path.join(a.work, "fe_" + tag)
            output = os.path.join(directory, "out")
            interrupt("suffusion-fe erosion stage", [tool("suffusion-fe"), scene, "--output", output], directory,
                      [output], signal_number, failures, started=output)
    for failure in failures:
        print("FAILED " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

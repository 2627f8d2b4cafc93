#!/usr/bin/python3
"""The fuzz battery: every executable, every numeric option, every card key and every kind of input
file, given hostile values. Each case must end with exit 0 (a valid result) or exit 2 (one line on
stderr naming the option, key or file), within its time limit, with no NaN or infinity in any output
and no *.partial file left behind; after an exit 2, no output at all.

    fuzz_battery.py TOOL --bin DIR --source DIR --work DIR

TOOL is suffusion-point, suffusion-dem, suffusion-calibrate or suffusion-fe. The tables of numeric
options below are checked against each tool's --help, so that a new option cannot be forgotten; every
law's numeric card keys and their ranges come from the law registry (suffusion-point
--print-card-keys json), so that a new key or law cannot be forgotten either. Runs are kept tiny
(few steps, few spheres, one fit iteration) so that a tool's battery takes seconds.
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

HOSTILE_VALUES = ["nan", "inf", "-inf", "-1", "0", "1e308", "", "abc"]
# Values no option can take: they must be refused, never run.
NEVER_VALID = {"nan", "inf", "-inf", "", "abc"}
TIME_LIMIT_SECONDS = 60
NON_FINITE = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf|infinity)(?![A-Za-z_])", re.IGNORECASE)
# JSON keys whose null is a documented answer ("did not fail", "no update made", "no strength
# reduction asked for").
NULLABLE_KEYS = {"fe_at_failure", "t_at_failure", "us_per_update", "fos_initial"}

# Numeric options per command, with the arguments that keep a valid run short. Every option that
# --help lists with a FLOAT, INT or UINT value must be here, and nothing else.
POINT_OPTIONS = ["--p0", "--axial-strain", "--eta", "--fe-max", "--continue-axial-strain", "--failure-strain",
                 "--steps", "--tol"]
DEM_OPTIONS = {
    "pack": ["--n", "--p0", "--seed", "--compaction-friction", "--friction", "--d-min", "--d-max", "--radius-mean",
             "--radius-spread", "--density", "--kn-over-d", "--kt-over-kn", "--damping", "--dt-fraction",
             "--unbalanced", "--threads"],
    "triaxial": ["--p3", "--axial-strain", "--inertial-number", "--strain-rate", "--record", "--damping", "--threads"],
    "erode": ["--eta", "--fe-max", "--p3", "--inertial-number", "--batch-fe", "--budget", "--failure-strain",
              "--continue-axial-strain", "--unbalanced", "--threads"],
}
CALIBRATE_OPTIONS = ["--confining", "--e0", "--points", "--grading-cube-ratio", "--step-strain", "--tol",
                     "--volumetric-weight", "--max-iterations", "--threads"]


class Battery:
    def __init__(self, arguments):
        self.bin = arguments.bin
        self.source = arguments.source
        self.work = arguments.work
        self.cases = 0
        self.failures = []
        self.durations = []
        self.environment = dict(os.environ, OMP_NUM_THREADS="1")

    # ---- running one case ------------------------------------------------------------------------
    def run(self, name, command, outputs, named, directory, limit=TIME_LIMIT_SECONDS, must_refuse=False):
        """Runs `command` in `directory`; `outputs` are the files it would write, `named` the
        strings of which one must appear in a refusal (the option, the key, the file)."""
        self.cases += 1
        for path in outputs:
            if os.path.isdir(path):
                shutil.rmtree(path)
            elif os.path.exists(path):
                os.remove(path)
        started = time.monotonic()
        try:
            result = subprocess.run(command, cwd=directory, capture_output=True, text=True, errors="replace",
                                    timeout=limit, env=self.environment)
        except subprocess.TimeoutExpired:
            self.fail(name, command, "still running after %d s" % limit)
            return None
        seconds = time.monotonic() - started
        self.durations.append((seconds, name))
        problems = []
        if result.returncode not in (0, 2):
            problems.append("exit %d" % result.returncode)
        if must_refuse and result.returncode == 0:
            problems.append("accepted")
        if result.returncode == 2:
            lines = [line for line in result.stderr.splitlines() if line.strip()]
            if len(lines) != 1:
                problems.append("%d lines on stderr, not one" % len(lines))
            if not any(text in result.stderr for text in named):
                problems.append("the message names none of %s" % named)
            left = [path for path in outputs if os.path.exists(path)]
            if left:
                problems.append("refused but wrote %s" % left)
        if result.returncode == 0:
            problems += self.check_outputs(outputs)
        partial = [os.path.join(root, name) for root, _, names in os.walk(directory) for name in names
                   if ".partial" in name]
        if partial:
            problems.append("left %s" % partial)
        if problems:
            self.fail(name, command, "; ".join(problems) + "\n      stderr: " + result.stderr.strip()[-600:])
        return result.returncode, seconds

    def check_outputs(self, outputs):
        problems = []
        for path in outputs:
            files = [path]
            if os.path.isdir(path):
                files = [os.path.join(root, name) for root, _, names in os.walk(path) for name in names]
            for file in files:
                if file.endswith(".json"):
                    problems += self.check_json(file)
                elif file.endswith(".csv"):
                    with open(file, errors="replace") as text:
                        for number, line in enumerate(text, 1):
                            if NON_FINITE.search(line):
                                problems.append("%s line %d: %s" % (file, number, line.strip()[:120]))
                                break
        return problems

    def check_json(self, file):
        try:
            with open(file) as text:
                value = json.load(text)
        except ValueError as error:
            return ["%s: not valid JSON (%s)" % (file, error)]
        problems = []

        def walk(node, key):
            if isinstance(node, dict):
                for k, v in node.items():
                    walk(v, k)
            elif isinstance(node, list):
                for v in node:
                    walk(v, key)
            elif isinstance(node, float) and not math.isfinite(node):
                problems.append("%s: %s is %s" % (file, key, node))
            elif node is None and key not in NULLABLE_KEYS:
                problems.append("%s: %s is null" % (file, key))
        walk(value, "")
        return problems

    def fail(self, name, command, reason):
        self.failures.append("%s\n      %s\n      %s" % (name, " ".join(repr(c) if c == "" else c for c in command),
                                                        reason))

    def directory(self, name):
        path = os.path.join(self.work, name)
        os.makedirs(path, exist_ok=True)
        return path

    # ---- tables against --help -------------------------------------------------------------------
    def numeric_options_in_help(self, command):
        """The options that --help lists with a numeric value."""
        text = subprocess.run(command + ["--help"], capture_output=True, text=True).stdout
        return {match.group(1) for match in
                re.finditer(r"^\s+(?:-\w,)?(--[\w-]+) (?:FLOAT|INT|UINT)\b", text, re.MULTILINE)}

    def check_table(self, name, command, table):
        listed = self.numeric_options_in_help(command)
        self.cases += 1
        if listed != set(table):
            self.fail(name + " option table", command + ["--help"],
                      "--help lists %s, the battery's table %s" % (sorted(listed), sorted(table)))

    # ---- hostile files ---------------------------------------------------------------------------
    def hostile_copies(self, original, directory, stem):
        """The file truncated at half its length, empty, and binary garbage of its size."""
        with open(original, "rb") as source:
            data = source.read()
        extension = os.path.splitext(original)[1]
        copies = {}
        for kind, content in (("truncated", data[:len(data) // 2]), ("empty", b""),
                              ("garbage", bytes((i * 197 + 89) % 256 for i in range(max(len(data), 64))))):
            path = os.path.join(directory, "%s_%s%s" % (stem, kind, extension))
            with open(path, "wb") as target:
                target.write(content)
            copies[kind] = path
        return copies

    # ---- card keys from the law registry -------------------------------------------------------
    def card_keys(self):
        """{model: [key, ...]} of the registry's keys, each key a dict (name, number, required, low, high,
        low_open, high_open, only_with)."""
        output = subprocess.run([os.path.join(self.bin, "suffusion-point"), "--print-card-keys", "json"],
                                capture_output=True, text=True, check=True).stdout
        return {model: law["keys"] for model, law in json.loads(output).items()}

    def card_tables(self):
        """{key: (low, high, low_open, high_open, required)} of every numeric key of every law."""
        ranges = {}
        for keys in self.card_keys().values():
            for key in keys:
                if key["number"]:
                    ranges[key["name"]] = (key["low"], key["high"], key["low_open"], key["high_open"],
                                           key["required"])
        return ranges

    def numeric_keys(self, model, only_with=None):
        """The numeric keys of a model that belong to a card without condition (only_with None) or only
        under the condition {key: value}."""
        return [key["name"] for key in self.card_keys()[model] if key["number"] and key["only_with"] == only_with]

    def card_cases(self, base_card, ranges, keys, run_card, directory):
        """For every key: missing, wrong type, "NaN" as a string, just and far outside its range."""
        for key in keys:
            low, high, low_open, high_open, required = ranges[key]
            variants = {"missing": None, "wrong type": [1.0], "NaN string": "NaN",
                        "just below": low if low_open else low - max(abs(low), 1.0) * 1e-6,
                        "just above": high if high_open else high * (1 + 1e-6),
                        "far below": -1e300, "far above": 1e300}
            for variant, value in variants.items():
                card = dict(base_card)
                if variant == "missing":
                    card.pop(key, None)
                else:
                    card[key] = value
                path = os.path.join(directory, "card_%s_%s.json" % (key, variant.replace(" ", "_")))
                with open(path, "w") as text:
                    json.dump(card, text)
                run_card("card %s %s" % (key, variant), path, [key], variant != "missing" or required)


# ---- the tools ----------------------------------------------------------------------------------
def point_battery(b):
    tool = os.path.join(b.bin, "suffusion-point")
    directory = b.directory("point")
    card = os.path.join(b.source, "material", "cards", "seed_table2.json")
    out, summary = os.path.join(directory, "out.csv"), os.path.join(directory, "summary.json")
    # The quickest runs: 21 planes, few steps, and the erosion test (which every option affects).
    with open(card) as text:
        quick = json.load(text)
    quick["planes"] = "bazant-oh-21"
    quick_card = os.path.join(directory, "quick.json")
    with open(quick_card, "w") as text:
        json.dump(quick, text)
    base = [tool, "--card", quick_card, "--out", out, "--summary", summary]
    b.check_table("suffusion-point", [tool], POINT_OPTIONS)
    for option in POINT_OPTIONS:
        for value in HOSTILE_VALUES:
            for test in ("drained-triaxial", "erosion"):
                arguments = ["--test", test, option, value]
                if option != "--steps":
                    arguments += ["--steps", "20"]
                if option != "--axial-strain":
                    arguments += ["--axial-strain", "0.01"]
                b.run("point %s %s %r" % (test, option, value), base + arguments, [out, summary], [option], directory,
                      must_refuse=value in NEVER_VALID)

    def run_card(name, path, named, must_refuse=True):
        b.run("point " + name, [tool, "--card", path, "--test", "drained-triaxial", "--steps", "20",
                                "--axial-strain", "0.01", "--out", out, "--summary", summary],
              [out, summary], named, directory, must_refuse=must_refuse)
    ranges = b.card_tables()
    b.card_cases(quick, ranges, b.numeric_keys("chang-hicher"), run_card, directory)
    hertz = dict(quick, contact_elasticity="hertz-mindlin", grain_shear_modulus=29e9, kn_over_d=1.7e10,
                 kp_over_kn=0.015)
    b.card_cases(hertz, ranges, b.numeric_keys("chang-hicher", {"contact_elasticity": "hertz-mindlin"}), run_card,
                 directory)
    for kind, path in b.hostile_copies(card, directory, "card").items():
        run_card("card file " + kind, path, [path])
    path_file = os.path.join(directory, "path.csv")
    with open(path_file, "w") as text:
        text.write("fe,mode11,inc11,mode22,inc22,mode33,inc33,mode12,inc12,mode13,inc13,mode23,inc23\n")
        for step in range(20):
            text.write("0,strain,0.0005,stress,0,stress,0,strain,0,strain,0,strain,0\n")
    b.run("point path file", base + ["--test", path_file], [out, summary], [path_file], directory)
    for kind, path in b.hostile_copies(path_file, directory, "path").items():
        b.run("point path file " + kind, base + ["--test", path], [out, summary], [path], directory,
              must_refuse=kind != "truncated")


def dem_battery(b):
    tool = os.path.join(b.bin, "suffusion-dem")
    directory = b.directory("dem")
    pack = os.path.join(directory, "sample.pack")
    out, summary = os.path.join(directory, "out.csv"), os.path.join(directory, "summary.json")
    pack_out = os.path.join(directory, "out.pack")
    if b.run("dem pack for the others", [tool, "pack", "--n", "50", "--out", pack], [pack], [], directory)[0] != 0:
        return
    # The extraction's shortest valid runs: a tiny fe_max in batches.
    short = {"pack": [tool, "pack", "--n", "50", "--out", pack_out, "--summary", summary],
             "triaxial": [tool, "triaxial", "--in", pack, "--axial-strain", "0.002", "--out", out, "--summary", summary],
             "erode": [tool, "erode", "--in", pack, "--eta", "0", "--criterion", "size", "--fe-max", "0.002",
                       "--batch-fe", "0.002", "--out", out, "--summary", summary]}
    outputs = {"pack": [pack_out, summary], "triaxial": [out, summary], "erode": [out, summary]}
    for command, options in DEM_OPTIONS.items():
        b.check_table("suffusion-dem " + command, [tool, command], options)
        for option in options:
            for value in HOSTILE_VALUES:
                arguments = list(short[command])
                if option in arguments:  # replaced, not given twice
                    at = arguments.index(option)
                    del arguments[at:at + 2]
                b.run("dem %s %s %r" % (command, option, value), arguments + [option, value], outputs[command],
                      [option], directory, must_refuse=value in NEVER_VALID)
    # In range for the option's check ([0, 0.5] m, 0 = off) but no grain: refused by the command.
    b.run("dem pack --radius-mean 1e-300", short["pack"] + ["--radius-mean", "1e-300"], outputs["pack"],
          ["--radius-mean"], directory, must_refuse=True)
    grading = os.path.join(directory, "grading.csv")
    with open(grading, "w") as text:
        text.write("diameter,percent_passing\n0.0005,0\n0.001,50\n0.0015,100\n")
    for kind, path in b.hostile_copies(grading, directory, "grading").items():
        b.run("dem pack grading " + kind, short["pack"] + ["--grading", path], outputs["pack"], [path], directory,
              must_refuse=kind != "truncated")
    for kind, path in b.hostile_copies(pack, directory, "pack").items():
        for command in ("triaxial", "erode"):
            arguments = list(short[command])
            arguments[arguments.index(pack)] = path
            b.run("dem %s pack %s" % (command, kind), arguments, outputs[command], [path], directory,
                  must_refuse=True)


def calibrate_battery(b):
    tool = os.path.join(b.bin, "suffusion-calibrate")
    directory = b.directory("calibrate")
    with open(os.path.join(b.source, "material", "cards", "seed_table2.json")) as text:
        quick = json.load(text)
    quick["planes"] = "bazant-oh-21"
    start = os.path.join(directory, "start.json")
    with open(start, "w") as text:
        json.dump(quick, text)
    curve = os.path.join(directory, "triaxial.csv")
    subprocess.run([os.path.join(b.bin, "suffusion-point"), "--card", start, "--test", "drained-triaxial",
                    "--axial-strain", "0.03", "--steps", "60", "--out", curve], check=True, capture_output=True)
    out, report = os.path.join(directory, "card.json"), os.path.join(directory, "report")
    base = [tool, "--triaxial", curve, "--start", start, "--out", out, "--report", report, "--no-figure",
            "--max-iterations", "1", "--points", "5"]
    b.check_table("suffusion-calibrate", [tool], CALIBRATE_OPTIONS)
    for option in CALIBRATE_OPTIONS:
        for value in HOSTILE_VALUES:
            arguments = list(base)
            if option in arguments:
                at = arguments.index(option)
                del arguments[at:at + 2]
            b.run("calibrate %s %r" % (option, value), arguments + [option, value], [out, report], [option],
                  directory, must_refuse=value in NEVER_VALID)
    for kind, path in b.hostile_copies(curve, directory, "triaxial").items():
        arguments = list(base)
        arguments[arguments.index(curve)] = path
        b.run("calibrate triaxial file " + kind, arguments, [out, report], [path], directory,
              must_refuse=kind != "truncated")
    for kind, path in b.hostile_copies(start, directory, "start").items():
        arguments = list(base)
        arguments[arguments.index(start)] = path
        b.run("calibrate start card " + kind, arguments, [out, report], [path], directory, must_refuse=True)
    targets = os.path.join(b.source, "dem_calibration", "calibrate", "seed_targets.json")
    for kind, path in b.hostile_copies(targets, directory, "targets").items():
        b.run("calibrate targets file " + kind, [tool, "--targets", path, "--start", start, "--out", out, "--report",
                                                 report, "--max-iterations", "1"], [out, report], [path], directory,
              must_refuse=True)
    for entry in ("kn_over_d=nan", "kn_over_d=1e300", "e0=abc", "e0=", "lambda=inf"):
        b.run("calibrate --fix " + entry, base + ["--fix", entry], [out, report], [entry.split("=")[0]], directory,
              must_refuse=True)


def scene_entries(text):
    """[(section path, entry, default)] of a PRM text as --print-parameters writes it."""
    sections, entries = [], []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line.startswith("subsection "):
            sections.append(line[len("subsection "):].strip())
        elif line == "end":
            sections.pop()
        elif line.startswith("set "):
            name, _, value = line[len("set "):].partition("=")
            entries.append((list(sections), name.strip(), value.strip()))
    return entries


def numeric(value):
    """Whether a default is numbers only: '2', '1, 10', '0, 0; 1, 1', '1: 19e3'."""
    tokens = [token for token in re.split(r"[,;:\s]+", value) if token]
    try:
        return bool(tokens) and all(math.isfinite(float(token)) for token in tokens)
    except ValueError:
        return False


# Numeric scene entries whose default is empty, with how a value is written in them.
FE_EMPTY_NUMERIC_ENTRIES = {("Materials", "Unit weights"): "1: %s", ("Materials", "Saturated unit weights"): "1: %s"}


def fe_battery(b):
    tool = os.path.join(b.bin, "suffusion-fe")
    directory = b.directory("fe")
    base_scene = os.path.join(b.source, "tests", "fe_app", "scenes", "column_erosion.prm")
    with open(base_scene) as text:
        base = text.read().replace("material/cards/", os.path.join(b.source, "material", "cards") + "/")
    scene = os.path.join(directory, "scene.prm")
    output = os.path.join(directory, "out")
    listed = subprocess.run([tool, "--print-parameters"], capture_output=True, text=True).stdout
    entries = [(sections, name, "%s") if (tuple(sections), name) not in FE_EMPTY_NUMERIC_ENTRIES else
               (sections, name, FE_EMPTY_NUMERIC_ENTRIES[(tuple(sections), name)])
               for sections, name, default in scene_entries(listed)
               if numeric(default) or (tuple(sections), name) in FE_EMPTY_NUMERIC_ENTRIES]
    b.cases += 1
    if len(entries) < 20:
        b.fail("fe scene entries", [tool, "--print-parameters"], "only %d numeric entries found" % len(entries))
    # Every value through one --check of all the scenes: a process per value would spend minutes
    # starting MPI, a run per accepted value longer still. The base scene itself is run, to show
    # that what --check accepts runs to a result.
    cases = []
    for sections, name, form in entries:
        for value in HOSTILE_VALUES:
            override = "".join("subsection %s\n" % section for section in sections) + \
                       "set %s = %s\n" % (name, form % value) + "end\n" * len(sections)
            path = os.path.join(directory, "scene_%d.prm" % len(cases))
            with open(path, "w") as text:
                text.write(base + "\n" + override)
            # An empty entry is a scene's way to say "none" (no rollers, no zone).
            cases.append((path, "%s %r" % ("/".join(sections + [name]), value), name,
                          value in NEVER_VALID and value != ""))
    # The keys of the Mohr-Coulomb and linear elastic cards, which only the FE application reads.
    card = os.path.join(b.source, "material", "cards", "dike_fill.json")

    def check_card(name, path, named, must_refuse):
        scene_path = os.path.join(directory, "scene_%d.prm" % len(cases))
        with open(scene_path, "w") as text:
            text.write(base.replace(card, path))
        cases.append((scene_path, name, named[0], must_refuse))
    ranges = b.card_tables()
    for model_card, keys in (("griffiths_lane_ex1.json", b.numeric_keys("mohr-coulomb")),
                             ("elastic_column.json", b.numeric_keys("linear-elastic"))):
        with open(os.path.join(b.source, "material", "cards", model_card)) as text:
            model = json.load(text)
        b.card_cases(model, ranges, keys, check_card, b.directory("fe/" + model_card.split(".")[0]))
    command = [tool, "--check"] + [case[0] for case in cases]
    try:
        result = subprocess.run(command, cwd=directory, capture_output=True, text=True, timeout=TIME_LIMIT_SECONDS)
    except subprocess.TimeoutExpired:
        b.fail("fe --check of %d scenes" % len(cases), command[:3], "still running after %d s" % TIME_LIMIT_SECONDS)
        return
    answers = {}
    for line in result.stdout.splitlines():
        for path in command[2:]:
            if line.startswith(path + ": ") or line.startswith("suffusion-fe: " + path + ": "):
                answers[path] = line
    for path, label, named, must_refuse in cases:
        b.cases += 1
        answer = answers.get(path)
        if answer is None:
            b.fail("fe " + label, [tool, "--check", path], "no answer line")
        elif must_refuse and answer == path + ": valid":
            b.fail("fe " + label, [tool, "--check", path], "accepted")
        elif answer != path + ": valid" and not (answer.startswith("suffusion-fe: %s: " % path) and named in answer):
            b.fail("fe " + label, [tool, "--check", path], "the refusal does not name %s: %s" % (named, answer))
    if result.returncode not in (0, 2) or result.stderr.strip():
        b.fail("fe --check", command[:3], "exit %d, stderr %s" % (result.returncode, result.stderr[-300:]))
    with open(scene, "w") as text:
        text.write(base)
    b.run("fe base scene", [tool, scene, "--output", output], [output], [], directory, limit=120)
    for kind, path in b.hostile_copies(scene, directory, "scene").items():
        b.run("fe scene file " + kind, [tool, path, "--output", output], [output], [path], directory, limit=120,
              must_refuse=kind != "truncated")
    for kind, path in b.hostile_copies(card, directory, "card").items():
        with open(scene, "w") as text:
            text.write(base.replace(card, path))
        b.run("fe card file " + kind, [tool, scene, "--output", output], [output], [path], directory,
              must_refuse=True)
    mesh = os.path.join(b.source, "meshes", "griffiths_lane_ex1_h1.5.msh")
    for kind, path in b.hostile_copies(mesh, directory, "mesh").items():
        with open(scene, "w") as text:
            text.write(base + "\nsubsection Geometry\n  set Source = gmsh\n  set Mesh file = %s\n"
                       "  set Monitor point = 0, 0\nend\n" % path)
        b.run("fe mesh file " + kind, [tool, scene, "--output", output], [output], [path], directory, limit=120,
              must_refuse=True)


BATTERIES = {"suffusion-point": point_battery, "suffusion-dem": dem_battery,
             "suffusion-calibrate": calibrate_battery, "suffusion-fe": fe_battery}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("tool", choices=sorted(BATTERIES))
    parser.add_argument("--bin", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    arguments = parser.parse_args()
    if os.path.isdir(arguments.work):
        shutil.rmtree(arguments.work)
    os.makedirs(arguments.work)
    battery = Battery(arguments)
    started = time.monotonic()
    BATTERIES[arguments.tool](battery)
    print("%s: %d cases, %d failed, %.1f s" % (arguments.tool, battery.cases, len(battery.failures),
                                                time.monotonic() - started))
    print("slowest: " + ", ".join("%s %.1f s" % (name, seconds) for seconds, name in
                                   sorted(battery.durations, reverse=True)[:5]))
    for failure in battery.failures:
        print("FAILED " + failure)
    return 1 if battery.failures else 0


if __name__ == "__main__":
    sys.exit(main())

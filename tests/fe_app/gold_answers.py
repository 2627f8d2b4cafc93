#!/usr/bin/python3
"""Writes the gold files of the coarse erosion scenes: their answers as this build gives them.

    gold_answers.py FE_BINARY SCENES_DIR GOLD_DIR WORK_DIR

For every GOLD_DIR/<scene>.json, runs SCENES_DIR/<scene>.prm on one rank and rewrites the file
with the run's answers: the factors of safety (before erosion and at each reduction time), the
verdict (failed, t and fe at failure) and where the erosion stopped. The tests that run these
scenes (tests/fe_app/gold_answers.hpp) compare their answers with the files, so an answer that a
change of the code moves is seen. Rewrite them only after a change meant to move an answer, with
the reason and the old and new answers in the commit.
"""
import json
import os
import subprocess
import sys


def answers(summary):
    erosion = summary.get("erosion")
    return {"fos_initial": summary["fos_initial"],
            "fos_at": [{"t": entry["t"], "fos": entry["fos"]} for entry in summary["fos_at"]],
            "failed": summary["failed"],
            "fe_at_failure": summary["fe_at_failure"],
            "t_at_failure": summary["t_at_failure"],
            "erosion": None if erosion is None else {"completed": erosion["completed"],
                                                     "t_reached": erosion["t_reached"],
                                                     "fe_max_reached": erosion["fe_max_reached"]}}


def main():
    binary, scenes, gold_directory, work = sys.argv[1:5]
    for gold_file in sorted(f for f in os.listdir(gold_directory) if f.endswith(".json")):
        name = gold_file[:-len(".json")]
        output = os.path.join(work, name)
        run = subprocess.run([binary, os.path.join(scenes, name + ".prm"), "--output", output],
                             capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit("%s: suffusion-fe exited %d:\n%s" % (name, run.returncode, run.stderr))
        with open(os.path.join(output, "summary.json")) as text:
            got = answers(json.load(text))
        with open(os.path.join(gold_directory, gold_file), "w") as text:
            json.dump(got, text, indent=2)
            text.write("\n")
        print("%s: %s" % (name, json.dumps(got)))


if __name__ == "__main__":
    main()

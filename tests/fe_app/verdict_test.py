"""fe_app/scripts/verdict.py on made-up summaries: the FoS before erosion carries the monitor's
motion in the strongest-reduced trial that held against the unreduced gravity loading's, and
nothing where no trial held or no gravity motion is known; a FoS found along a continuation path
says whether it is a limit point, and an erosion path without a limit says so.

usage: verdict_test.py SOURCE_DIR"""
import json
import pathlib
import subprocess
import sys
import tempfile


def summary(trials, gravity):
    return {"scene": "made_up.prm", "fos_initial": 1.25, "monitor_displacement_gravity": gravity,
            "fos_at": [{"t": 0.0, "fe_max": 0.0, "fos": 1.25, "label": "before erosion", "trials": trials}],
            "failed": False, "erosion": {"completed": True, "t_reached": 1.0, "fe_max_reached": 0.1},
            "wall_seconds": 1.0, "ranks": 1, "threads_per_rank": 1, "newton_iterations_total": 10}


def first_row(script, content):
    with tempfile.TemporaryDirectory() as folder:
        pathlib.Path(folder, "summary.json").write_text(json.dumps(content))
        output = subprocess.run([sys.executable, script, folder], check=True, capture_output=True, text=True).stdout
    return output.splitlines()[1]


def main():
    script = str(pathlib.Path(sys.argv[1], "fe_app", "scripts", "verdict.py"))
    trials = [{"factor": 1.2, "held": True, "monitor_motion": 0.005},
              {"factor": 1.3, "held": False, "monitor_motion": 0.009},
              {"factor": 1.25, "held": True, "monitor_motion": 0.006}]
    row = first_row(script, summary(trials, [0.0024, -0.0032]))  # |gravity| = 0.004
    if "1.250  (monitor motion at F = 1.2500: 1.50 × that at F = 1)" not in row:
        sys.exit(f"verdict_test: the held trial at 1.25 should move 1.50 × gravity's; got: {row}")
    for content in (summary([trials[1]], [0.0024, -0.0032]), summary(trials, None)):
        row = first_row(script, content)
        if "monitor motion" in row or not row.rstrip().endswith("1.250"):
            sys.exit(f"verdict_test: no motion without a held trial and a gravity motion; got: {row}")
    along_path = summary([], None)
    along_path["fos_at"][0].update({"limit_reached": True, "limit": "plateau", "path": []})
    row = first_row(script, along_path)
    if not row.rstrip().endswith("1.250  (limit point: plateau)"):
        sys.exit(f"verdict_test: a limit point should say so; got: {row}")
    along_path["fos_at"][0].update({"limit_reached": False, "limit": "no limit in 60 steps"})
    along_path["erosion"] = {"completed": False, "t_reached": 0.1, "fe_max_reached": 0.016, "limit_reached": False,
                             "limit": "no limit in 60 steps", "path": [{"omega": 1.0, "t": 0.1}, {"omega": 2.0, "t": 0.27}]}
    with tempfile.TemporaryDirectory() as folder:
        pathlib.Path(folder, "summary.json").write_text(json.dumps(along_path))
        lines = subprocess.run([sys.executable, script, folder], check=True, capture_output=True, text=True).stdout.splitlines()
    if "no limit reached: no limit in 60 steps" not in lines[1] or "reached no limit" not in lines[2] or "0.2700" not in lines[2]:
        sys.exit(f"verdict_test: a path without a limit should say so; got: {lines}")
    print("verdict_test: ok")


if __name__ == "__main__":
    main()

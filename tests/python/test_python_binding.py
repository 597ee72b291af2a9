#!/usr/bin/python3
"""suspflow._core from Python (docs/python.md), against the apps.

    /usr/bin/python3 tests/python/test_python_binding.py BUILD_DIR

- A scene run from Python writes bitwise the app's timeseries.tsv and the same summary.json
  (wall time aside); a scene given as a dict runs like its TOML file.
- A bad key raises SceneError with the apps' line, its file, line and key; so does a bad override.
- Views: positions is a read-only view that follows the state across steps; the pair arrays
  match the pair count; velocities and the cell have their shapes; stress and its parts are in
  one unit.
- The GIL is released while the engine runs: another Python thread makes progress meanwhile.
- SIGINT (Ctrl-C) during run() leaves a checkpoint and raises KeyboardInterrupt; run(resume=True)
  in a new process finishes with the uninterrupted run's time series, bitwise.
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

BUILD = sys.argv[1]
ENV = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1", PYTHONPATH=os.path.join(BUILD, "python"))
os.environ.update(OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
sys.path.insert(0, os.path.join(BUILD, "python"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checklist import check, failures  # noqa: E402
from engine_scene import SCENE, same_bytes  # noqa: E402
import suspflow  # noqa: E402



def summary_without_wall(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        s = json.load(f)
    s.pop("wall_seconds")
    return s


with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "scene.toml")
    with open(path, "w") as f:
        f.write(SCENE)
    app = subprocess.run([os.path.join(BUILD, "apps", "suspflow-shear"), path, "--out", os.path.join(tmp, "app")],
                         env=ENV, capture_output=True, text=True)
    check(app.returncode == 0, f"the app runs the scene: exit {app.returncode}"
          + ("" if app.returncode == 0 else " " + app.stderr[-200:]))

    sim = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "python")})
    rows = []
    result = sim.run(progress=rows.append)
    check(result["status"] == "complete", f"run() completes: {result}")
    check(same_bytes(os.path.join(tmp, "app", "timeseries.tsv"), os.path.join(tmp, "python", "timeseries.tsv")),
          "a Python run writes bitwise the app's timeseries.tsv")
    check(summary_without_wall(os.path.join(tmp, "app")) == summary_without_wall(os.path.join(tmp, "python")),
          "and the same summary.json, wall time aside")
    check([round(r, 9) for r in rows] == [round(0.01 * k, 9) for k in range(1, 7)],
          f"progress is called at each output time and the end: {rows}")

    as_dict = suspflow.Simulation({"run": {"flow": "shear", "rate": 0.05, "strain": 0.06},
                                   "particles": {"generator": {"n": 100, "phi": 0.54, "aspect": [1, 1, 1], "seed": 5}},
                                   "numerics": {"threads": 1}, "output": {"dir": os.path.join(tmp, "dict")}})
    as_dict.run()
    check(same_bytes(os.path.join(tmp, "app", "timeseries.tsv"), os.path.join(tmp, "dict", "timeseries.tsv")),
          "a scene given as a dict runs as its TOML file")

    # Bad input: the apps' line, with its parts.
    bad = os.path.join(tmp, "bad.toml")
    with open(bad, "w") as f:
        f.write(SCENE.replace("rate = 0.05", "rate = 0.05\nrtae = 1"))
    try:
        suspflow.Simulation(bad)
        check(False, "a bad key raises")
    except suspflow.SceneError as e:
        check(e.file == bad and e.line == 4 and e.key == "run.rtae" and "unknown key run.rtae" in str(e),
              f"a bad key raises SceneError naming file, line and key: {e} ({e.file}, {e.line}, {e.key})")
    try:
        suspflow.Simulation(path, overrides={"run.rate": -1})
        check(False, "a bad override raises")
    except suspflow.SceneError as e:
        check(str(e) == "override run.rate=-1: run.rate = -1 is out of range; expected rate > 0" and e.expected == "rate > 0"
              and e.key == "run.rate", f"a bad override raises one line naming the override (not an app's option), with the range: {e} ({e.expected})")

    # Views across steps.
    stepper = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "steps")})
    x = stepper.positions
    before = x.copy()
    stepper.step(10)
    check(x.shape == (100, 3) and not x.flags.writeable, f"positions is a read-only (N, 3) view: {x.shape}")
    check((x == stepper.positions).all() and (x != before).any(), "the view follows the state across steps")
    check(stepper.steps == 10 and stepper.strain > 0, f"step(10) took 10 steps: {stepper.steps}, strain {stepper.strain}")
    check(len(stepper.pair_i) == len(stepper.pair_j) == len(stepper.pair_gap) == len(stepper.pair_contact),
          "the pair arrays have one entry per pair")
    check(stepper.velocities.shape == (100, 3) and stepper.cell.shape == (3, 3) and stepper.radii.shape == (100,),
          "velocities, cell and radii have their shapes")
    check(stepper.response["kappa"] > 2, f"the response of the latest solve: kappa {stepper.response['kappa']:.4g}")
    parts = stepper.stress_parts
    total = sum(parts.values())
    check(abs(total - stepper.stress).max() < 1e-9 * abs(total).max() and abs(stepper.stress[0, 1] - stepper.response["kappa"]) < 1e-9 * stepper.response["kappa"],
          "stress_parts add up to stress, in the same unit (eta0 eps_dot: stress[0, 1] is kappa)")
    try:
        x[0, 0] = 1.0
        check(False, "views are read-only")
    except ValueError:
        check(True, "views are read-only")

    # The GIL is released while the engine steps.
    long_run = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "gil")})
    ticks = []
    worker = threading.Thread(target=long_run.run, kwargs={"strain": 0.1})
    worker.start()
    while worker.is_alive():
        ticks.append(time.monotonic())
        time.sleep(0.005)
    worker.join()
    check(len(ticks) > 20, f"another thread ran while the engine stepped ({len(ticks)} ticks)")
    check(suspflow.read_summary(os.path.join(tmp, "gil"))["strain"] == 0.1, "run(strain=0.1) runs to that strain")

    # Ctrl-C in a run: a checkpoint, KeyboardInterrupt, and a bitwise resume.
    whole = subprocess.run([os.path.join(BUILD, "apps", "suspflow-shear"), path, "--strain", "0.3",
                            "--set", "output.checkpoint_interval=0.05", "--out", os.path.join(tmp, "whole")],
                           env=ENV, capture_output=True, text=True)
    check(whole.returncode == 0, "the uninterrupted run")
    cut = os.path.join(tmp, "cut")
    code = ("import suspflow, sys\n"
            f"sim = suspflow.Simulation({path!r}, overrides={{'output.dir': {cut!r}, 'run.strain': 0.3,"
            " 'output.checkpoint_interval': 0.05})\n"
            "try:\n    sim.run()\nexcept KeyboardInterrupt as e:\n    print('interrupted:', e)\n    sys.exit(75)\n")
    child = subprocess.Popen([sys.executable, "-c", code], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    deadline = time.time() + 120
    while not os.path.exists(os.path.join(cut, "checkpoint.bin")) and child.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=120)
    check(child.returncode == 75 and "checkpoint written" in out,
          f"SIGINT raises KeyboardInterrupt after a checkpoint: exit {child.returncode} {out.strip()} {err[-200:]}")
    check(not os.path.exists(os.path.join(cut, "summary.json")), "the interrupted run is not complete")
    resume = ("import suspflow\n"
              f"sim = suspflow.Simulation({path!r}, overrides={{'output.dir': {cut!r}, 'run.strain': 0.3,"
              " 'output.checkpoint_interval': 0.05})\n"
              "print(sim.run(resume=True)['status'])\n")
    again = subprocess.run([sys.executable, "-c", resume], env=ENV, capture_output=True, text=True)
    check(again.returncode == 0 and "complete" in again.stdout, f"run(resume=True) finishes: {again.stderr[-300:]}")
    check(same_bytes(os.path.join(tmp, "whole", "timeseries.tsv"), os.path.join(cut, "timeseries.tsv")),
          "the resumed run's time series equals the uninterrupted run's, bitwise")

sys.exit(1 if failures else 0)

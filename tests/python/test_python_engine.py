#!/usr/bin/python3
"""suspflow.Simulation as an engine (docs/python.md): state in and out as arrays, step and run
mixed, runs extended, state saved and loaded, callbacks, forces by origin.

    /usr/bin/python3 tests/python/test_python_engine.py BUILD_DIR

- A simulation built from arrays (the positions, radii and box of a scene's own packing) runs
  bitwise as the scene does, and its run folder's scene.toml reruns it with the app.
- The state at t = 0 is evaluated when read (stress, pairs), and the run after that read is still
  the app's, bitwise.
- A complete run extended by run(strain=longer), and an app's run by --resume --strain, equal the
  run made that long from the start (with the first run's window), bitwise.
- step() then run() runs from the state reached and keeps it as start.bin; save() and load()
  continue bitwise; callback(sim) comes every n steps; bad arrays raise one line naming them.
- Every public name has a docstring.
- A doublet in contact: contact and repulsive forces equal and opposite, the spring's kn * overlap
  along the line of centres; the hydrodynamic force balances them.
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

BUILD = sys.argv[1]
ENV = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
os.environ.update(OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
sys.path.insert(0, os.path.join(BUILD, "python"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checklist import check, failures  # noqa: E402
from engine_scene import SCENE, same_bytes  # noqa: E402
import suspflow  # noqa: E402

SHEAR = os.path.join(BUILD, "apps", "suspflow-shear")


def series(folder):
    return os.path.join(folder, "timeseries.tsv")


def app(*args):
    r = subprocess.run([SHEAR, *args], env=ENV, capture_output=True, text=True)
    check(r.returncode == 0, f"suspflow-shear {' '.join(args)}: exit {r.returncode} {r.stderr[-300:]}")
    return r


with tempfile.TemporaryDirectory() as tmp:
    path = os.path.join(tmp, "scene.toml")
    with open(path, "w") as f:
        f.write(SCENE)
    app(path, "--out", os.path.join(tmp, "app"))

    # The state at t = 0, read before any step, and a run after that read.
    sim = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "read")})
    kappa0 = sim.response["kappa"]
    check(kappa0 > 0 and abs(sim.stress).max() > 0 and len(sim.pair_i) > 0,
          f"the state at t = 0 is evaluated when read: kappa {kappa0:.4g}, {len(sim.pair_i)} pairs")
    x0, radii, box = sim.positions.copy(), sim.radii.copy(), np.diag(sim.cell).copy()
    sim.run()
    check(same_bytes(series(os.path.join(tmp, "app")), series(os.path.join(tmp, "read"))),
          "a run after reading the state at t = 0 is the app's, bitwise")

    # From arrays.
    arrays = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "arrays")},
                                 positions=x0, radii=radii, box=box)
    arrays.run()
    check(same_bytes(series(os.path.join(tmp, "app")), series(os.path.join(tmp, "arrays"))),
          "a simulation from the packing's arrays runs bitwise as the scene")
    app(os.path.join(tmp, "arrays", "scene.toml"), "--out", os.path.join(tmp, "arrays_again"))
    check(same_bytes(series(os.path.join(tmp, "arrays")), series(os.path.join(tmp, "arrays_again"))),
          "and its run folder's scene.toml reruns it with the app")
    for kwargs, words in [({"positions": x0[:, :2], "radii": radii, "box": box}, "positions: expected an array of shape (n, 3)"),
                          ({"positions": x0, "radii": radii[:-1], "box": box}, "radii: expected an array of shape (100,)"),
                          ({"positions": x0, "radii": 2 * radii, "box": box}, "radii: the smallest is 2; expected 1"),
                          ({"positions": x0, "radii": radii}, "positions, radii, box: give all three or none"),
                          ({"positions": x0, "radii": radii, "box": [1, -1, 1]}, "box: expected three edges")]:
        try:
            suspflow.Simulation(path, **kwargs)
            check(False, f"refused: {words}")
        except suspflow.SceneError as e:
            check(str(e).startswith(words), f"bad arrays raise one line naming them: {e}")

    # Extension: in Python and with the app, against the longer run from the start.
    app(path, "--strain", "0.1", "--set", "output.transient=0.03", "--out", os.path.join(tmp, "long"))
    sim = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "extended")})
    sim.run()
    result = sim.run(strain=0.1)
    check(result["status"] == "complete" and same_bytes(series(os.path.join(tmp, "long")), series(os.path.join(tmp, "extended"))),
          f"run(strain=0.1) after a complete run of 0.06 is the run of 0.1, bitwise: {result['status']}")
    app(path, "--out", os.path.join(tmp, "app_extended"))
    r = app(path, "--out", os.path.join(tmp, "app_extended"), "--resume", "--strain", "0.1")
    check("continuing the run of strain 0.06 to strain 0.1" in r.stderr
          and same_bytes(series(os.path.join(tmp, "long")), series(os.path.join(tmp, "app_extended"))),
          "the app's --resume --strain 0.1 continues a complete run bitwise")
    r = subprocess.run([SHEAR, path, "--out", os.path.join(tmp, "app_extended"), "--resume", "--strain", "0.2",
                        "--set", "output.transient=0.05"], env=ENV, capture_output=True, text=True)
    check(r.returncode == 2 and "expected transient = 0.03" in r.stderr,
          f"another averaging window is refused in one line: {r.returncode} {r.stderr.strip()}")

    # step() then run(), save() and load(), callbacks.
    stepped = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "stepped")})
    stepped.step(25)
    at = stepped.strain
    calls = []
    result = stepped.run(strain=0.08, callback=lambda s: calls.append(s.steps), every=7)
    rows = suspflow.read_timeseries(os.path.join(tmp, "stepped"))
    check(result["status"] == "complete" and abs(rows["strain"][0] - at) < 1e-12 and abs(rows["strain"][-1] - 0.08) < 1e-12,
          f"step() then run() runs from the state reached: rows from {rows['strain'][0]:.6g} to {rows['strain'][-1]:.6g}")
    check(os.path.exists(os.path.join(tmp, "stepped", "start.bin")), "and keeps that state as start.bin")
    check(len(calls) > 2 and all(b - a == 7 for a, b in zip(calls, calls[1:])), f"callback every 7 steps: {calls[:4]}")
    stepped.step(5)
    check(stepped.strain > 0.08, "step() after run() goes on from the run's end")

    a = suspflow.Simulation(path, overrides={"output.dir": os.path.join(tmp, "saved")})
    a.step(20)
    a.save(os.path.join(tmp, "state.bin"))
    a.step(30)
    b = suspflow.Simulation.load(os.path.join(tmp, "state.bin"))
    check(isinstance(b, suspflow.Simulation) and b.steps == 20, f"load() gives a Simulation at the saved step: {b.steps}")
    b.step(30)
    check((a.positions == b.positions).all() and (a.velocities == b.velocities).all(),
          "save() then load() continues bitwise")
    try:
        suspflow.Simulation.load(os.path.join(tmp, "state.bin"), overrides={"physics.mu_static": 2.0})
        check(False, "load() refuses another physics")
    except suspflow.SceneError as e:
        check("written for another scene" in str(e) and "mu_static" in str(e), f"load() refuses another physics in one line: {e}")
    start = suspflow.Simulation.load(os.path.join(tmp, "stepped", "start.bin"))
    check(abs(start.strain - at) < 1e-15, "start.bin loads the state the run started from")
    try:
        a.positions = x0
        check(False, "positions cannot be set after steps")
    except suspflow.SceneError as e:
        check("set them before the first step" in str(e), f"positions after steps: {e}")

    # A doublet in contact (surfaces overlapping by 0.002 a), frictionless, in a large box.
    doublet = suspflow.Simulation({"run": {"flow": "shear", "rate": 0.05, "strain": 0.01},
                                   "physics": {"mu_static": 0.0, "mu_dynamic": 0.0, "kn": 1e4},
                                   "numerics": {"threads": 1}, "output": {"dir": os.path.join(tmp, "doublet")}},
                                  positions=[[5, 5, 5], [6.998, 5, 5]], radii=[1, 1], box=[12, 12, 12])
    f = doublet.forces
    contact, repulsive = f["contact"], f["repulsive"]
    check(abs(contact[0] + contact[1]).max() < 1e-12 and abs(repulsive[0] + repulsive[1]).max() < 1e-12,
          f"contact and repulsive forces are equal and opposite: {contact[0]}, {repulsive[0]}")
    # Along the line of centres the contact load is the spring's kn * overlap (the shear drives
    # no normal dashpot force on a pair along x); across it, the tangential dashpot's response
    # to the imposed flow.
    check(abs(contact[0, 0] + 1e4 * 0.002) < 1e-9 and contact[0, 2] == 0 and repulsive[0, 0] < 0 and not repulsive[0, 1:].any(),
          f"the spring pushes the spheres apart with kn * overlap = 20, repulsion along the line of centres: {contact[0]}")
    check(abs(f["hydrodynamic"] + contact + repulsive + f["brownian"]).max() < 1e-12, "the hydrodynamic force balances them")
    check(doublet.torques["repulsive"].shape == (2, 3) and not doublet.torques["repulsive"].any(), "repulsion has no torque")

    check("EngineError" in dir(suspflow) and suspflow.EngineError is not None, "EngineError is exported")
    bare = [n for n in dir(suspflow.Simulation) if not n.startswith("_") and not (getattr(suspflow.Simulation, n).__doc__ or "").strip()]
    bare += [n for n in suspflow.__all__ if n != "__version__" and not (getattr(suspflow, n).__doc__ or "").strip()]
    check(not bare, f"every public name has a docstring: {bare or 'yes'}")

sys.exit(1 if failures else 0)

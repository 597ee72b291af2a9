"""suspflow from Python: run, step and look at a dense suspension (docs/python.md), and the
tools around the runs: campaigns (suspflow-campaign), their analysis (suspflow-analyze), the
figures (suspflow-figures) and exports (suspflow-export).

    import suspflow
    sim = suspflow.Simulation("scenes/default.toml", overrides={"run.strain": 0.2})
    sim.run()                       # the run folder, exactly as suspflow-shear writes it
    kappa = suspflow.read_timeseries(sim.run_folder)["kappa"]

The engine (Simulation, SceneError, EngineError, NumericalFailure) loads on first use, so the analysis and
campaign modules work where the compiled module is not built.
"""
import json
import os

# The release: the project's (CMakeLists.txt) and the package's (pyproject.toml), held equal by
# tests/python/test_package_api.py.
__version__ = "0.4.0"
__all__ = ["Simulation", "SceneError", "EngineError", "NumericalFailure", "read_timeseries", "read_summary", "__version__"]
_ENGINE = ("Simulation", "SceneError", "EngineError", "NumericalFailure", "scene_text")


def __getattr__(name):
    if name in _ENGINE:
        from . import simulation
        return getattr(simulation, name)
    raise AttributeError(f"module 'suspflow' has no attribute {name!r}")


def __dir__():
    """The module's names with the engine's, which load on first use."""
    return sorted(set(globals()) | set(_ENGINE))


def read_timeseries(folder):
    """timeseries.tsv of a run folder as {column: numpy array}."""
    import numpy as np
    with open(os.path.join(folder, "timeseries.tsv")) as f:
        rows = [line.rstrip("\n").split("\t") for line in f if not line.startswith("#")]
    names = rows[0]
    data = np.array([[float(x) for x in row] for row in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(names)}


def read_summary(folder):
    """summary.json of a run folder as a dict."""
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)

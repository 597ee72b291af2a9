"""simulation.py: the engine (suspflow._core) behind suspflow.Simulation (docs/python.md).

    import suspflow
    sim = suspflow.Simulation("scenes/default.toml", overrides={"run.strain": 0.2})
    sim.run()                       # the run folder, exactly as suspflow-shear writes it
    kappa = suspflow.read_timeseries(sim.run_folder)["kappa"]

A scene is a TOML file path, a TOML text, or a dict of its tables; `overrides` are the apps'
--set pairs.  A bad scene raises SceneError with the apps' one-line message, and its `file`,
`line`, `key` and `expected` (the allowed range) where the message names them.
"""
import os
import re

from . import _core
from .campaign_spec import _toml_value

NumericalFailure = _core.NumericalFailure
EngineError = _core.EngineError


class SceneError(ValueError):
    """A scene, override or configuration the engine refuses: the apps' one-line message."""

    def __init__(self, message):
        if message.startswith("--set "):   # the engine names an override as the apps' option
            message = "override " + message[len("--set "):]
        super().__init__(message)
        self.message = message
        where = re.match(r"^(.*?):(\d+): ", message)
        self.file = where.group(1) if where else message.split(":", 1)[0]
        self.line = int(where.group(2)) if where else None
        key = re.search(r"\b((?:run|particles|physics|numerics|output)(?:\.[A-Za-z_0-9\[\]]+)+)", message)
        self.key = key.group(1) if key else None
        self.expected = message.split("; expected ", 1)[1] if "; expected " in message else None


def scene_text(scene):
    """TOML text of a scene given as a dict of tables ({"run": {...}, "particles": {"generator": {...}}});
    a list of dicts becomes an array of tables ([[run.stage]])."""
    lines = []

    def table(d, name):
        plain = {k: v for k, v in d.items() if not isinstance(v, dict) and not _is_tables(v)}
        if name and (plain or not d):
            lines.append(f"\n[{name}]")
        for k, v in plain.items():
            lines.append(f"{k} = {_toml_value(v)}")
        for k, v in d.items():
            if _is_tables(v):
                for item in v:
                    lines.append(f"\n[[{name + '.' if name else ''}{k}]]")
                    for kk, vv in item.items():
                        lines.append(f"{kk} = {_toml_value(vv)}")
        for k, v in d.items():
            if isinstance(v, dict):
                table(v, f"{name}.{k}" if name else k)

    table(scene, "")
    return "\n".join(lines).lstrip("\n") + "\n"


def _is_tables(v):
    return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)


class Simulation(_core.Simulation):
    """One scene's simulation: a World at t = 0 and its step program, in the scene's units
    (lengths in a, the smaller radius; strain; forces in F_H; stresses in eta0 eps_dot).

    Simulation(scene, overrides=None, positions=None, radii=None, box=None)
        scene: a path to a TOML file, a TOML text, or a dict of tables.  overrides:
        {"dotted.key": value} or ["dotted.key=value", ...], applied as the apps' --set.
        positions (n, 3), radii (n,) and box (lx, ly, lz), given together: the particles at
        t = 0 in the undeformed orthogonal cell (the smallest radius is 1), instead of the
        scene's configuration or generator.  Positions are taken into the box.
    Simulation.load(path, overrides=None): the state that save(path) wrote.

    The state is read through read-only views (no copies; read them again after a step):
    positions, velocities and angular_velocities (non-affine) (n, 3), radii (n,), cell (3, 3;
    columns are the edge vectors), the pair arrays pair_i, pair_j, pair_gap, pair_contact,
    pair_sliding.  stress and stress_parts (copies) are those of the latest solve in
    eta0 eps_dot, so stress[0, 1] is kappa in simple shear; response holds kappa, lambda0,
    lambda3, pressure and angle (degrees).  forces and torques give (n, 3) arrays per origin.
    Before the first step the state at t = 0 is evaluated when first read.  Setting positions
    before the first step or run starts the simulation from them."""

    def __init__(self, scene, overrides=None, positions=None, radii=None, box=None):
        sets = _sets(overrides)
        arrays = {"positions": positions, "radii": radii, "box": None if box is None else [float(b) for b in box]}
        try:
            if isinstance(scene, dict):
                super().__init__(scene_text(scene), "<dict scene>", "", sets, **arrays)
            elif isinstance(scene, (str, os.PathLike)) and "\n" not in str(scene) and "=" not in str(scene):
                super().__init__("", str(scene), str(scene), sets, **arrays)
            elif isinstance(scene, str):
                super().__init__(scene, "<scene text>", "", sets, **arrays)
            else:
                raise TypeError("scene must be a path, a TOML text or a dict")
        except _core.EngineError as e:
            raise SceneError(str(e)) from None

    @classmethod
    def load(cls, path, overrides=None):
        """The simulation that save(path) kept, continuing bitwise as the saved one would have.
        overrides: [numerics] keys, output.dir (default runs/loaded), output.overwrite and
        output.checkpoint_interval; another key that differs from the saved scene is refused."""
        sim = cls.__new__(cls)
        try:
            _core.Simulation.__init__(sim, saved=str(path), overrides=_sets(overrides))
        except _core.EngineError as e:
            raise SceneError(str(e)) from None
        return sim

    def run(self, strain=None, resume=False, progress=None, verbose=False, callback=None, every=0):
        """The run of the scene into its run folder (output.dir), as the apps write it, the GIL
        released; returns {"status", "kappa", "kappa_sem", "steps", "wall_seconds"}.

        strain: the strain to reach (absolute; as the apps' --strain).  From t = 0 the run is the
        app's, bitwise.  After step() it runs from the state reached (its first row is a solve
        there) and keeps that state as start.bin in the folder.  After a complete run, or with
        resume=True on a complete folder, a longer strain continues it: bitwise the run made that
        long from the start, with the first run's averaging window.  resume=True continues an
        interrupted run from its checkpoint.  progress(strain) is called at every output time;
        callback(sim) every `every` steps, or at every output time when every = 0, with the live
        state (it may read and save(), not step or run).  Ctrl-C stops at the end of the step
        with a checkpoint and raises KeyboardInterrupt."""
        try:
            return super().run(0.0 if strain is None else float(strain), resume, progress, verbose, callback, int(every))
        except _core.EngineError as e:
            raise SceneError(str(e)) from None

    def step(self, n=1):
        """n steps of the scene's integrator, no outputs; may be mixed with run()."""
        try:
            return super().step(int(n))
        except _core.EngineError as e:
            raise SceneError(str(e)) from None

    @property
    def positions(self):
        """Particle centres (n, 3) in a, lab frame: a read-only view of the engine's memory.
        Setting them (an (n, 3) array) before the first step or run starts from them."""
        return _core.Simulation.positions.__get__(self)

    @positions.setter
    def positions(self, value):
        try:
            _core.Simulation.positions.__set__(self, value)
        except _core.EngineError as e:
            raise SceneError(str(e)) from None

    def save(self, path):
        """Writes the whole state (particles, pairs and their springs, cell, clock, solver state)
        to path atomically; Simulation.load(path) continues from it."""
        return super().save(str(path))


def _sets(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={_toml_value(v)}" for k, v in overrides.items()]
    return [str(o) for o in overrides]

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


class SceneError(ValueError):
    """A scene, override or configuration the engine refuses: the apps' one-line message."""

    def __init__(self, message):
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
    """One scene's simulation.  `scene`: a path to a TOML file, a TOML text, or a dict of tables.
    `overrides`: {"dotted.key": value} or ["dotted.key=value", ...], applied as the apps' --set.

    run(strain=None, resume=False, progress=None, verbose=False): the run of the scene (to `strain`
    when given, as the apps' --strain) into its run folder (output.dir), the GIL released; progress(strain) is called at every output time; Ctrl-C
    stops at the end of the step with a checkpoint and raises KeyboardInterrupt.
    step(n): n steps without outputs.  Views (read-only, no copies): positions, velocities,
    angular_velocities (n, 3), radii (n,), cell (3, 3; columns are the edge vectors); the pair
    arrays pair_i, pair_j, pair_gap, pair_contact, pair_sliding are those of the current pair
    list (read them again after a step); stress_parts, views of the stress by origin in F_H/a^2.
    stress (3, 3) and response (kappa, lambda0, lambda3,
    pressure, angle in degrees) are those of the latest solve, in eta0 eps_dot and eta0."""

    def __init__(self, scene, overrides=None):
        sets = self._sets(overrides)
        try:
            if isinstance(scene, dict):
                super().__init__(scene_text(scene), "<dict scene>", "", sets)
            elif isinstance(scene, (str, os.PathLike)) and "\n" not in str(scene) and "=" not in str(scene):
                super().__init__("", str(scene), str(scene), sets)
            elif isinstance(scene, str):
                super().__init__(scene, "<scene text>", "", sets)
            else:
                raise TypeError("scene must be a path, a TOML text or a dict")
        except _core.EngineError as e:
            raise SceneError(str(e)) from None

    @staticmethod
    def _sets(overrides):
        if overrides is None:
            return []
        if isinstance(overrides, dict):
            return [f"{k}={_toml_value(v)}" for k, v in overrides.items()]
        return [str(o) for o in overrides]

    def run(self, strain=None, resume=False, progress=None, verbose=False):
        try:
            return super().run(0.0 if strain is None else float(strain), resume, progress, verbose)
        except _core.EngineError as e:
            raise SceneError(str(e)) from None

"""campaign_spec: read a campaign TOML file and expand it into resolved scenes.

A campaign is a base scene, scene keys applied to every run, axes (lists, log- or
linearly spaced ranges, integer ranges) whose Cartesian product gives the runs, and
optional [[group]] tables, each adding or replacing axes (the runs are the union of the
groups' products). Each run is its base scene and the keys set on top of it; the app
applies them (--resolve), so a run's scene is what the app makes of them, by its own override
rules. Format and examples: docs/campaigns.md. Bad input raises CampaignError, whose message
names the campaign file and the key.
"""
import itertools
import json
import math
import os
import re
import tomllib

# Short axis names for the keys a campaign sweeps most; any dotted scene key works too.
SHORT_KEYS = {"flow": "run.flow", "rate": "run.rate", "stress": "run.stress", "strain": "run.strain", "beta3": "run.beta3",
              "phi": "particles.generator.phi", "size_ratio": "particles.generator.size_ratio",
              "ratio": "particles.generator.size_ratio", "n": "particles.generator.n",
              "seed": "particles.generator.seed"}
# How a key appears in a run id, and the order of the id's parts (other keys follow, seed last).
ID_NAMES = {"particles.generator.phi": "phi", "particles.generator.size_ratio": "ratio",
            "particles.generator.n": "n", "run.flow": "", "run.beta3": "beta3", "run.rate": "rate", "run.stress": "stress", "run.strain": "strain",
            "particles.generator.seed": "seed"}
ID_ORDER = ["particles.generator.phi", "particles.generator.size_ratio", "particles.generator.n",
            "run.flow", "run.beta3", "run.rate", "run.stress", "run.strain"]
FLOWS = ("shear", "extension", "mixed")
SPEC_FORMS = ("values", "log", "linear", "range")


class CampaignError(Exception):
    """Bad campaign input; the message names the file and the key."""


class Run:
    """One expanded run: its id, axis values {dotted key: value}, the base scene file (None: the
    app's embedded default scene) and the scene keys set on top of it, in the order the app's
    --set applies them ([scene], the group's scene keys, the axes). The app resolves them."""

    def __init__(self, run_id, values, base, keys, flow):
        self.id, self.values, self.base, self.keys, self.flow = run_id, values, base, keys, flow

    def sets(self):
        """The --set arguments: key=value, each value written as TOML."""
        return [f"{k}={_toml_value(v)}" for k, v in self.keys]


class Campaign:
    def __init__(self, path, root, runs, axis_keys, name):
        self.path, self.root, self.runs, self.axis_keys, self.name = path, root, runs, axis_keys, name


def _load_toml(path, what):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        raise CampaignError(f"cannot read {what} {path}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f"{path}: TOML syntax error: {e}") from None


def _flatten(table, prefix=""):
    """{"a": {"b": 1}} -> {"a.b": 1}; arrays and scalars are leaves."""
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _round_sig(x, digits):
    return float(f"{x:.{digits}g}")


def axis_values(spec, where):
    """The values of one axis: a list, {values = [...]}, {log = [lo, hi], count = k},
    {linear = [lo, hi], count = k} (both rounded to `digits` significant digits, default 3)
    or {range = [first, last]} (integers, inclusive, optional step)."""
    if isinstance(spec, list):
        values = spec
    elif isinstance(spec, dict):
        forms = [f for f in SPEC_FORMS if f in spec]
        if len(forms) != 1:
            raise CampaignError(f"{where}: expected a list or a table with exactly one of "
                                f"{', '.join(SPEC_FORMS)}; got keys {', '.join(spec) or 'none'}")
        form = forms[0]
        allowed = {"values": {"values"}, "log": {"log", "count", "digits"},
                   "linear": {"linear", "count", "digits"}, "range": {"range", "step"}}[form]
        unknown = set(spec) - allowed
        if unknown:
            raise CampaignError(f"{where}: unknown key {sorted(unknown)[0]} in a {form} axis; "
                                f"allowed: {', '.join(sorted(allowed))}")
        values = _spaced(form, spec, where)
    else:
        raise CampaignError(f"{where}: expected a list of values or a table "
                            f"({{log = [lo, hi], count = k}}, {{range = [a, b]}}, ...)")
    if not values:
        raise CampaignError(f"{where}: an axis needs at least one value")
    for v in values:
        if isinstance(v, (dict, list)):
            raise CampaignError(f"{where}: axis values must be numbers, strings or booleans; got {v!r}")
    if len(set(map(repr, values))) != len(values):
        raise CampaignError(f"{where}: repeated values in {values}")
    return values


def _pair(spec, form, where, kind):
    pair = spec[form]
    if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(x, kind) and not isinstance(x, bool)
                                                               for x in pair)):
        raise CampaignError(f"{where}: {form} must be two numbers [first, last]")
    return pair


def _spaced(form, spec, where):
    if form == "values":
        if not isinstance(spec["values"], list):
            raise CampaignError(f"{where}: values must be a list")
        return spec["values"]
    if form == "range":
        first, last = _pair(spec, "range", where, int)
        step = spec.get("step", 1)
        if not isinstance(step, int) or step <= 0 or last < first:
            raise CampaignError(f"{where}: range needs first <= last and an integer step > 0")
        return list(range(first, last + 1, step))
    lo, hi = _pair(spec, form, where, (int, float))
    count, digits = spec.get("count"), spec.get("digits", 3)
    if not isinstance(count, int) or count < 1:
        raise CampaignError(f"{where}: count must be an integer >= 1")
    if not isinstance(digits, int) or not 1 <= digits <= 17:
        raise CampaignError(f"{where}: digits must be an integer 1..17")
    if form == "log" and not (0 < lo < hi):
        raise CampaignError(f"{where}: log range needs 0 < first < last; got [{lo}, {hi}]")
    if form == "linear" and not lo < hi:
        raise CampaignError(f"{where}: linear range needs first < last; got [{lo}, {hi}]")
    if count == 1:
        return [_round_sig(float(lo), digits)]
    if form == "log":
        ratio = math.log(hi / lo) / (count - 1)
        return [_round_sig(lo * math.exp(k * ratio), digits) for k in range(count)]
    return [_round_sig(lo + k * (hi - lo) / (count - 1), digits) for k in range(count)]


def read_axes(table, where):
    """{dotted scene key: values} in file order. Short names (phi, rate, ...) map to scene
    keys; nested tables (physics.mu = [...] unquoted) are flattened."""
    axes = {}

    def walk(t, prefix):
        for k, v in t.items():
            name = prefix + k
            if isinstance(v, dict) and not any(f in v for f in SPEC_FORMS):
                walk(v, name + ".")
                continue
            key = SHORT_KEYS.get(name, name)
            if key in axes:
                raise CampaignError(f"{where}: axis {name} given twice (as {key})")
            axes[key] = axis_values(v, f"{where}.{name}")

    walk(table, "")
    for v in axes.get("run.flow", []):
        if v not in FLOWS:
            raise CampaignError(f"{where}.flow: {v!r} is not a flow; expected shear, extension or mixed")
    return axes


def _id_part(key, value):
    if isinstance(value, float):
        text = f"{value:g}"
    elif isinstance(value, bool):
        text = "true" if value else "false"
    else:
        text = str(value)
    text = re.sub(r"[^A-Za-z0-9.+-]", "-", text)
    name = ID_NAMES.get(key, key.split(".")[-1])
    return f"{name}{text}"


def run_id(values):
    keys = [k for k in ID_ORDER if k in values]
    keys += [k for k in values if k not in ID_ORDER and k != "particles.generator.seed"]
    keys += [k for k in ["particles.generator.seed"] if k in values]
    return "_".join(_id_part(k, values[k]) for k in keys)


def load_campaign(path, root_override=None):
    """Parse and expand a campaign file: a Campaign with every run's resolved scene."""
    data = _load_toml(path, "campaign")
    where = os.path.relpath(path)
    folder = os.path.dirname(os.path.abspath(path))
    unknown = set(data) - {"campaign", "scene", "axes", "group"}
    if unknown:
        raise CampaignError(f"{where}: unknown table {sorted(unknown)[0]}; "
                            "allowed: [campaign], [scene], [axes], [[group]]")
    head = data.get("campaign", {})
    unknown = set(head) - {"name", "root", "base"}
    if unknown:
        raise CampaignError(f"{where}: unknown key campaign.{sorted(unknown)[0]}; allowed: name, root, base")
    root = root_override or head.get("root")
    if not isinstance(root, str) or not root:
        raise CampaignError(f"{where}: missing campaign.root (the output folder, relative to where you run)")
    name = head.get("name", os.path.splitext(os.path.basename(path))[0])

    base_path, base_flow = None, None
    if "base" in head:
        base_path = os.path.abspath(os.path.join(folder, head["base"]))
        base_flow = _load_toml(base_path, "base scene").get("run", {}).get("flow")
    common = _flatten(data.get("scene", {}))
    shared = read_axes(data.get("axes", {}), f"{where}: axes")
    groups = data.get("group", [{}])
    if not isinstance(groups, list) or not groups:
        raise CampaignError(f"{where}: group must be an array of tables ([[group]])")

    runs, seen, axis_keys = [], {}, list(shared)
    for g_index, group in enumerate(groups):
        g_where = f"{where}: group {g_index + 1}"
        group = dict(group)
        g_scene = group.pop("scene", {})
        if not isinstance(g_scene, dict):
            raise CampaignError(f"{g_where}: scene must be a table of scene keys")
        g_scene = _flatten(g_scene)
        axes = dict(shared)
        axes.update(read_axes(group, g_where))
        # Seed slowest: a campaign cut short has every point, at fewer seeds.
        seed = "particles.generator.seed"
        if seed in axes:
            axes = {seed: axes[seed], **{k: v for k, v in axes.items() if k != seed}}
        axis_keys += [k for k in axes if k not in axis_keys]
        for combo in itertools.product(*axes.values()):
            values = dict(zip(axes, combo))
            keys = []
            for layer in (common, g_scene, values):
                for k, v in layer.items():
                    if k == "particles.config" and isinstance(v, str):  # relative to the campaign file
                        v = os.path.normpath(os.path.join(folder, v))
                    keys.append((k, v))
            keys.append(("numerics.threads", 1))  # one thread per run; runs fill the cores
            # The flow picks the app: the last layer that names it, else the base scene.
            flow = next((v for k, v in reversed(keys) if k == "run.flow"), base_flow)
            if flow not in FLOWS:
                raise CampaignError(f"{g_where}: run.flow must be shear, extension or mixed (give it in "
                                    "[scene] or as an axis); the app that runs a scene is chosen by it")
            rid = run_id(values)
            if rid in seen:
                raise CampaignError(f"{g_where}: run {rid} is produced twice (also by group {seen[rid]}); "
                                    "make the groups' axes differ")
            seen[rid] = g_index + 1
            runs.append(Run(rid, values, base_path, keys, flow))
    # Seed by seed over all groups too (a stable sort keeps the groups' order within a seed).
    runs.sort(key=lambda r: (r.values.get("particles.generator.seed") is None,
                             r.values.get("particles.generator.seed", 0)))
    return Campaign(os.path.abspath(path), root, runs, axis_keys, name)


# ---------------------------------------------------------------- values as the app's --set reads them

def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a valid TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")

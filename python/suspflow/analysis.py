"""suspflow_analysis: read run folders, group them over seeds, and average (ensembles).

Shared by scripts/suspflow-analyze (the table) and scripts/figures.py (the paper's figures).
A run folder holds summary.json (finished run) and scene.toml; a folder with scene.toml but
no summary.json is a failed (or unfinished) run. Bad input raises AnalysisError, whose
message names the file; the command-line tools turn it into one line and exit status 2.
A table may be stored compressed (name.tsv.gz, as scripts/campaign_archive.py keeps them).
"""
import gzip
import json
import math
import os
import re
import sys
import tomllib

import numpy as np

# Response functions averaged over the runs of a point, in table order.
QUANTITIES = ["kappa", "lambda0", "lambda3", "angle", "pressure", "eta", "N1", "N2", "eta_E",
              "contacts_per_particle", "sliding_fraction", "order", "max_overlap"]
# A parameter point: everything but the seed.
KEY_FIELDS = ["flow", "phi", "size_ratio", "rate", "n"]


class AnalysisError(Exception):
    """Bad input; the message names the offending path."""


def _round(x):
    # The resolved scene writes 0.050000000000000003; group it with summary.json's 0.05.
    return None if x is None else float(f"{float(x):.10g}")


def _number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def read_scene(path):
    """The few scene keys the analysis needs; None for what is absent (config-file runs)."""
    try:
        with open(path, "rb") as f:
            scene = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise AnalysisError(f"cannot read {path}: {e}") from None
    run = scene.get("run", {})
    gen = scene.get("particles", {}).get("generator", {})
    return {"flow": run.get("flow"), "beta3": run.get("beta3"), "rate": run.get("rate"), "strain": run.get("strain"),
            "control": run.get("control"), "stress": run.get("stress"),
            "n": gen.get("n"), "phi": gen.get("phi"), "size_ratio": gen.get("size_ratio"),
            "seed": gen.get("seed")}


def read_summary(path):
    try:
        with open(path) as f:
            summary = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise AnalysisError(f"cannot read {path}: {e}") from None
    if not isinstance(summary, dict):
        raise AnalysisError(f"cannot read {path}: expected a JSON object")
    for q in QUANTITIES:
        v = summary.get(q)
        if v is not None and not (isinstance(v, dict) and (v.get("mean") is None or _number(v["mean"]))):
            raise AnalysisError(f"cannot read {path}: {q} is not {{\"mean\": number, \"sem\": number}}")
    return summary


def _open_text(path):
    return gzip.open(path, "rt") if path.endswith(".gz") else open(path)


# Time-series columns of archived runs under the names summary.json gives them now.
ARCHIVED_COLUMNS = {"angle_deg": "angle", "p": "pressure", "Z": "contacts_per_particle",
                    "p_contact": "pressure_contact", "p_repulsive": "pressure_repulsive"}


def read_timeseries(path, warn=sys.stderr):
    """timeseries.tsv as {column name: numpy array}, archived column names read as today's.

    A run killed while writing (kill -9, power loss) can leave one torn last line without its
    newline: it is dropped with a warning; a damaged line anywhere else is an error."""
    try:
        with _open_text(path) as f:
            text = f.read()
        lines = text.split("\n")
        if lines[-1] != "":
            print(f"{path}: dropping a torn last line (the run was killed while writing it)", file=warn)
        lines = [l for l in lines[:-1] if l.strip() and not l.startswith("#")]
        names = lines[0].split("\t")
        data = np.array([[float(x) for x in l.split("\t")] for l in lines[1:]], ndmin=2)
        if data.size and data.shape[1] != len(names):
            raise ValueError(f"{data.shape[1]} columns, header has {len(names)}")
    except (OSError, EOFError, IndexError, ValueError) as e:
        raise AnalysisError(f"cannot read {path}: {e}") from None
    names = [ARCHIVED_COLUMNS.get(name, name) for name in names]
    return {name: data[:, i] if data.size else np.array([]) for i, name in enumerate(names)}


def read_pair_distribution(path):
    """(meta, g): meta from the '# bin = .. range = ..' line, g[r2 bin, r1 bin]."""
    meta = {}
    try:
        with _open_text(path) as f:
            for line in f:
                if line.startswith("#"):
                    for k, v in re.findall(r"(\w+)\s*=\s*([^\s=]+)", line[1:]):
                        try:
                            meta[k] = float(v)
                        except ValueError:
                            pass
        g = np.loadtxt(path, comments="#", ndmin=2)
    except (OSError, EOFError, ValueError) as e:
        raise AnalysisError(f"cannot read {path}: {e}") from None
    if "bin" not in meta or "range" not in meta:
        raise AnalysisError(f"cannot read {path}: no '# bin = .. range = ..' line")
    n = int(round(2 * meta["range"] / meta["bin"]))
    if g.shape != (n, n):
        raise AnalysisError(f"cannot read {path}: matrix is {g.shape[0]}x{g.shape[1]}, "
                            f"bin and range imply {n}x{n}")
    return meta, g


def read_contact_angles(path):
    """{'theta_deg', 'g_c', 'count'} arrays."""
    cols = read_timeseries(path)  # same layout: comments, a tab header, numeric rows
    if not {"theta_deg", "g_c"} <= set(cols):
        raise AnalysisError(f"cannot read {path}: header lacks theta_deg and g_c")
    return cols


class Run:
    def __init__(self, folder, summary, scene):
        self.folder, self.summary = folder, summary
        s, sc = summary or {}, scene or {}
        # summary.json is authoritative for what it has; the scene supplies the rest.
        flow = s.get("flow", sc.get("flow"))
        if flow == "mixed":   # one point per vorticity parameter
            flow = f"mixed beta3={s.get('beta3', sc.get('beta3')):g}"
        rate = _round(s.get("rate", sc.get("rate")))
        stress = s.get("stress", sc.get("stress"))
        if s.get("control", sc.get("control")) == "stress" and _number(stress):
            # A held stress is the point (its seeds take different rates): no rate of its own.
            flow, rate = f"{flow} stress={stress:g}", None
        self.key = (flow, _round(s.get("phi", sc.get("phi"))),
                    _round(s.get("size_ratio", sc.get("size_ratio"))), rate, s.get("n_particles", sc.get("n")))
        self.seed = sc.get("seed")
        self.strain = s.get("strain", sc.get("strain"))

    def value(self, q):
        """(mean, sem) of q in this run, or None where absent."""
        v = (self.summary or {}).get(q)
        if not isinstance(v, dict) or v.get("mean") is None:
            return None
        sem = v.get("sem")
        return float(v["mean"]), float(sem) if _number(sem) else math.nan

    def path(self, name):
        """The file of this run, or its compressed copy when only that exists."""
        plain = os.path.join(self.folder, name)
        return plain if os.path.exists(plain) or not os.path.exists(plain + ".gz") else plain + ".gz"


class Point:
    """The runs (over seeds) of one parameter point, and their ensemble statistics."""

    def __init__(self, key):
        self.key, self.runs, self.failed = key, [], []
        self.stats = {}

    def __getattr__(self, name):
        if name in KEY_FIELDS:
            return self.key[KEY_FIELDS.index(name)]
        raise AttributeError(name)

    def compute(self):
        for q in QUANTITIES:
            values = [v[0] for v in (r.value(q) for r in self.runs) if v is not None]
            m = len(values)
            if m == 0:
                continue
            # One rule for a point's error in every table and figure: over M >= 2 runs the spread
            # of the runs (std, and sem = std / sqrt(M)); a lone run's own block-average sem.
            std = float(np.std(values, ddof=1)) if m > 1 else math.nan
            sem = std / math.sqrt(m) if m > 1 else next(v[1] for v in (r.value(q) for r in self.runs) if v is not None)
            self.stats[q] = {"mean": float(np.mean(values)), "std": std, "sem": sem, "M": m}

    def mean(self, q):
        return self.stats[q]["mean"] if q in self.stats else math.nan

    def mean_error(self, q):
        """Standard error of the point's mean of q (nan where absent): the sem over seeds, but
        not below the runs' mean block sem / sqrt(M), since a spread from two or three seeds
        can be small by chance; the run's block sem where there is one run."""
        st = self.stats.get(q)
        if st is None:
            return math.nan
        if st["M"] == 1:
            return st["sem"]
        blocks = [v[1] for v in (r.value(q) for r in self.runs) if v is not None and math.isfinite(v[1])]
        floor = float(np.mean(blocks)) / math.sqrt(st["M"]) if blocks else 0.0
        return max(st["sem"], floor)

    def error(self, q):
        """Error bar: std over runs; the run's own (block) sem when there is one run."""
        if q not in self.stats:
            return math.nan
        st = self.stats[q]
        return st["std"] if st["M"] > 1 else st["sem"]


def find_run_folders(paths):
    """(finished, failed) folder lists: a folder with summary.json, or scene.toml alone.
    A root is searched recursively; the search does not descend into a run folder."""
    finished, failed = [], []
    for top in paths:
        if not os.path.isdir(top):
            raise AnalysisError(f"{top}: no such directory")
        found = len(finished) + len(failed)
        for folder, dirs, files in os.walk(top):
            dirs.sort()
            if "summary.json" in files:
                finished.append(folder)
            elif "scene.toml" in files:
                failed.append(folder)
            else:
                continue
            dirs.clear()
        if len(finished) + len(failed) == found:
            raise AnalysisError(f"{top}: no run folders (summary.json or scene.toml) found")
    return finished, failed


def _sort_key(key):
    return tuple((x is None, x) for x in key)


def load_points(paths):
    """Parameter points (sorted by flow, phi, size_ratio, rate, n) from run folders/roots."""
    finished, failed = find_run_folders(paths)
    points = {}

    def scene_of(folder):
        p = os.path.join(folder, "scene.toml")
        return read_scene(p) if os.path.exists(p) else None

    for folder in finished:
        run = Run(folder, read_summary(os.path.join(folder, "summary.json")), scene_of(folder))
        points.setdefault(run.key, Point(run.key)).runs.append(run)
    for folder in failed:
        run = Run(folder, None, scene_of(folder))
        points.setdefault(run.key, Point(run.key)).failed.append(run)
    result = [points[k] for k in sorted(points, key=_sort_key)]
    for p in result:
        p.compute()
    return result


def ensemble_warnings(points):
    """Runs that share a point but do not make an ensemble over seeds: the same seed twice
    (a rerun, e.g. a longer strain) or different strains."""
    notes = []
    for p in points:
        name = ", ".join(f"{k}={_fmt(v)}" for k, v in zip(KEY_FIELDS, p.key))
        seeds = [r.seed for r in p.runs if r.seed is not None]
        if len(set(seeds)) < len(seeds):
            notes.append(f"point {name}: the same seed in several runs: "
                         + ", ".join(f"{r.folder} (seed {r.seed})" for r in p.runs))
        strains = sorted({float(r.strain) for r in p.runs if _number(r.strain)})
        if len(strains) > 1:
            notes.append(f"point {name}: runs of different strain " + ", ".join(f"{x:g}" for x in strains))
    return notes


def present_quantities(points):
    return [q for q in QUANTITIES if any(q in p.stats for p in points)]


def _fmt(x):
    # "-": a parameter that is unknown (config-file runs); "n/a": a value that cannot be formed.
    if x is None:
        return "-"
    if isinstance(x, float):
        return "n/a" if math.isnan(x) else f"{x:.10g}"
    return str(x)


def _half_window_cells(point):
    """kappa's half-window test (stationarity.py) as TSV cells: first, its error, second, its
    error, steady (1, 0, or - where it cannot be judged)."""
    from . import stationarity
    t = stationarity.half_window(point)
    steady = "-" if t["steady"] is None else str(int(t["steady"]))
    return [_fmt(t.get(k, math.nan)) for k in ("first", "first_error", "second", "second_error")] + [steady]


HALF_WINDOW_COLUMNS = ["kappa_first_half", "kappa_first_half_error", "kappa_second_half",
                       "kappa_second_half_error", "kappa_steady"]


def write_tsv(points, path):
    qs = present_quantities(points)
    header = KEY_FIELDS + ["runs", "failed"] + [f"{q}_{s}" for q in qs for s in ("mean", "std", "sem")] \
        + HALF_WINDOW_COLUMNS
    with open(path, "w") as f:
        f.write("\t".join(header) + "\n")
        for p in points:
            row = [_fmt(x) for x in p.key] + [str(len(p.runs)), str(len(p.failed))]
            for q in qs:
                st = p.stats.get(q, {})
                row += [_fmt(st.get(s, math.nan)) for s in ("mean", "std", "sem")]
            row += _half_window_cells(p)
            f.write("\t".join(row) + "\n")


def _json_number(x):
    return None if isinstance(x, float) and math.isnan(x) else x


def to_json(points):
    out = []
    for p in points:
        d = dict(zip(KEY_FIELDS, p.key))
        d.update(runs=len(p.runs), failed=len(p.failed),
                 run_folders=[r.folder for r in p.runs], failed_folders=[r.folder for r in p.failed],
                 seeds=[r.seed for r in p.runs])
        d["quantities"] = {q: {k: _json_number(v) for k, v in st.items()} for q, st in p.stats.items()}
        from . import stationarity
        d["kappa_half_window"] = {k: _json_number(v) for k, v in stationarity.half_window(p).items()}
        out.append(d)
    return out


def markdown_table(points):
    from . import stationarity
    lines = ["| flow | phi | size_ratio | rate | N | kappa/eta0 (mean ± error) | M | failed | window |",
             "|---|---|---|---|---|---|---|---|---|"]
    for p in points:
        st, err = p.stats.get("kappa"), p.error("kappa")
        kappa = "n/a" if st is None else f"{st['mean']:.4g} ± " + ("n/a" if math.isnan(err) else f"{err:.2g}")
        window = stationarity.verdict(stationarity.half_window(p))
        lines.append(f"| {' | '.join(_fmt(x) for x in p.key)} | {kappa} | {len(p.runs)} | {len(p.failed)} | {window} |")
    return "\n".join(lines)


def _g(x, spec):
    """x in the format spec, but whole digits rather than an exponent below 1e6 (1170, not 1.17e+03)."""
    text = format(x, spec)
    return f"{x:.0f}" if "e+" in text and abs(x) < 1e6 else text


def _pm(point, q, digits=".3g"):
    if point is None or q not in point.stats:
        return "–"
    err = point.error(q)
    return _g(point.mean(q), digits) + ("" if math.isnan(err) else f" ± {_g(err, '.2g')}")


def flow_pairs(points):
    """(shear point or None, extension point or None) per (phi, size_ratio, rate, n), sorted."""
    pairs = {}
    for p in points:
        if p.flow in ("shear", "extension"):
            pairs.setdefault((p.phi, p.size_ratio, p.rate, p.n), {})[p.flow] = p
    return [(pairs[k].get("shear"), pairs[k].get("extension"))
            for k in sorted(pairs, key=lambda k: tuple((x is None, x) for x in k))]


def ratio_with_error(top, top_error, bottom, bottom_error):
    """top / bottom and its error from the two relative errors added in quadrature."""
    ratio = top / bottom
    return ratio, ratio * math.hypot(top_error / top, bottom_error / bottom)


def extension_over_shear(shear, ext):
    """kappa_ext / kappa_shear and its standard error from the two means' standard errors
    (Point.mean_error; nan where a point lacks kappa)."""
    if shear is None or ext is None or "kappa" not in shear.stats or "kappa" not in ext.stats:
        return math.nan, math.nan
    return ratio_with_error(ext.mean("kappa"), ext.mean_error("kappa"), shear.mean("kappa"), shear.mean_error("kappa"))


def beta3_of(flow):
    """The vorticity parameter of a point's flow: extension 0, shear 1, 'mixed beta3=B' B."""
    if flow == "extension":
        return 0.0
    if flow == "shear":
        return 1.0
    if isinstance(flow, str) and flow.startswith("mixed beta3="):
        return float(flow.split("=", 1)[1])
    return None


def flow_type_table(points):
    """The response functions against the flow type, beta3 from 0 (extension) to 1 (shear), per
    (phi, a2/a1, rate, n): ± is the std over runs (the run's block sem when it is alone)."""
    named = {0.0: "0 (extension)", 1.0: "1 (shear)"}
    rows = sorted((p for p in points if beta3_of(p.flow) is not None),
                  key=lambda p: tuple((x is None, x) for x in (p.phi, p.size_ratio, p.rate, p.n, beta3_of(p.flow))))
    lines = ["| phi | a2/a1 | rate | beta3 | runs | kappa/eta0 | lambda0/eta0 | lambda3/eta0 | angle (deg) "
             "| p/(eta0 eps_dot) | Z | sliding fraction |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in rows:
        b = beta3_of(p.flow)
        cells = [_fmt(p.phi), _fmt(p.size_ratio), _fmt(p.rate), named.get(b, _fmt(b)), str(len(p.runs)),
                 _pm(p, "kappa"), _pm(p, "lambda0"), _pm(p, "lambda3"), _pm(p, "angle", ".2f"),
                 _pm(p, "pressure"), _pm(p, "contacts_per_particle", ".3g"), _pm(p, "sliding_fraction", ".2g")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def flow_comparison_against(points, reference):
    """Shear beside extension at each point of points, with the same point of a reference
    archive (another model or numerics) in the last column: ± as in flow_comparison_table,
    ratios to two decimals; eps kappa/p is extension's."""
    ref = {(p.phi, p.size_ratio, p.rate, p.n): (s, e) for s, e in flow_pairs(reference) for p in [s or e]}

    def ratio(shear, ext):
        r, err = extension_over_shear(shear, ext)
        return "–" if math.isnan(r) else f"{r:.2f}" + ("" if math.isnan(err) else f" ± {err:.2f}")

    lines = ["| phi | a2/a1 | rate | seeds (shear, ext) | kappa shear | kappa ext | ext/shear | Z shear | Z ext "
             "| angle shear (deg) | angle ext (deg) | eps kappa/p ext | reference: kappa shear, ext, ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for shear, ext in flow_pairs(points):
        p = shear or ext
        rs, re_ = ref.get((p.phi, p.size_ratio, p.rate, p.n), (None, None))
        over_p = (f"{ext.mean('kappa') / ext.mean('pressure'):.2f}"
                  if ext is not None and "kappa" in ext.stats and "pressure" in ext.stats else "–")
        cells = [_fmt(p.phi), _fmt(p.size_ratio), _fmt(p.rate),
                 f"{len(shear.runs) if shear else 0}, {len(ext.runs) if ext else 0}",
                 _pm(shear, "kappa"), _pm(ext, "kappa"), ratio(shear, ext),
                 _pm(shear, "contacts_per_particle", ".2g"), _pm(ext, "contacts_per_particle", ".2g"),
                 _pm(shear, "angle", ".2f"), _pm(ext, "angle", ".2f"), over_p,
                 f"{_pm(rs, 'kappa')}, {_pm(re_, 'kappa')}, {ratio(rs, re_)}" if rs or re_ else "–"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def flow_comparison_table(points):
    """Shear beside extension at each (phi, a2/a1, rate): the table the paper's section 3 reads.
    ± is the std over runs (the run's block sem when it is alone); the ratio's ± is its
    standard error (from Point.mean_error); eps_dot kappa/p and eps_dot lambda0/p are extension's (p in eta0 eps_dot)."""
    lines = ["| phi | size_ratio | rate | runs (shear, ext) | kappa shear | kappa ext | ext/shear | Z shear | Z ext "
             "| angle shear (deg) | angle ext (deg) | eps kappa/p ext | eps lambda0/p ext |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for shear, ext in flow_pairs(points):
        any_point = shear or ext
        ratio, err = extension_over_shear(shear, ext)
        over_p = lambda q: (f"{ext.mean(q) / ext.mean('pressure'):.3g}"
                            if ext is not None and q in ext.stats and "pressure" in ext.stats else "–")
        cells = [_fmt(any_point.phi), _fmt(any_point.size_ratio), _fmt(any_point.rate),
                 f"{len(shear.runs) if shear else 0}, {len(ext.runs) if ext else 0}",
                 _pm(shear, "kappa"), _pm(ext, "kappa"),
                 "–" if math.isnan(ratio) else f"{ratio:.3f}" + ("" if math.isnan(err) else f" ± {err:.2g}"),
                 _pm(shear, "contacts_per_particle", ".2g"), _pm(ext, "contacts_per_particle", ".2g"),
                 _pm(shear, "angle", ".2f"), _pm(ext, "angle", ".2f"), over_p("kappa"), over_p("lambda0")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)

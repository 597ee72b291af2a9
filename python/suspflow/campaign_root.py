"""campaign_root: the on-disk layout of an expanded campaign and the state of its runs.

    ROOT/campaign.json      where it came from, the apps' folder, the axis keys
    ROOT/manifest.tsv       id, scene, run_dir (relative to ROOT), then one column per axis
    ROOT/scenes/<id>.toml   the resolved scene of each run (never touched by the app)
    ROOT/runs/<id>/         the run folder (the app's: timeseries, summary.json, checkpoints)
    ROOT/logs/<id>.log      every attempt's output; <id>.status the last attempt's exit
A run is complete when runs/<id>/summary.json exists (the app writes it last).
"""
import concurrent.futures
import fcntl
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.parse
from importlib import metadata

from . import campaign_origins
from . import commands
from . import campaign_spec as spec

REPO = commands.SOURCE_TREE
EXIT_MEANING = {0: "complete", 2: "bad input", 3: "runtime error", 4: "numerical failure",
                73: "running elsewhere (its folder is locked by another process)",
                75: "interrupted (checkpointed; resumes)"}
# Exit codes after which a run resumes on the next `run`/`slurm` without --retry-failed.
RESUMABLE = {73, 75}
APP_ENV = {"OMP_THREAD_LIMIT": "1", "OPENBLAS_NUM_THREADS": "1"}


class RootError(Exception):
    """A campaign folder that cannot be used; the message names it."""


def meaning(code):
    if code is None:
        return "unknown"
    if code >= 128:
        return f"killed by signal {code - 128} (resumes)"
    return EXIT_MEANING.get(code, f"exit {code}")


def resumable(code):
    return code in RESUMABLE or code >= 128


# ---------------------------------------------------------------- the apps

def has_apps(folder):
    return all(os.access(os.path.join(folder, f"suspflow-{flow}"), os.X_OK) for flow in spec.FLOWS)


def installed_from_build():
    """The apps of the build an installed package came from: pip records the folder it installed
    (build/python) in the package's direct_url.json (PEP 610), and the apps are beside it."""
    try:
        text = metadata.distribution("suspflow").read_text("direct_url.json")
        url = json.loads(text)["url"] if text else ""
    except (metadata.PackageNotFoundError, ValueError, KeyError):
        return None
    if not url.startswith("file://"):
        return None
    return os.path.join(os.path.dirname(urllib.parse.unquote(url[len("file://"):]).rstrip("/")), "apps")


def find_bin(explicit=None):
    """The folder of suspflow-shear/-extension: --bin, $SUSPFLOW_BIN, the source tree's build
    when the package is read from it, the build an installed package came from, or the folder
    of suspflow-shear on PATH, the first that is given or has the apps."""
    given = explicit or os.environ.get("SUSPFLOW_BIN")
    if given:
        folder = os.path.abspath(given)
        if not has_apps(folder):
            raise RootError(f"{folder}: no suspflow-shear/-extension/-mixed there; build the apps "
                            "(cmake --build build) or pass --bin")
        return folder
    on_path = shutil.which("suspflow-shear")
    candidates = [os.path.join(REPO, "build", "apps"), installed_from_build(),
                  os.path.dirname(on_path) if on_path else None]
    for folder in candidates:
        if folder and has_apps(folder):
            return os.path.abspath(folder)
    raise RootError(f"no suspflow-shear/-extension/-mixed in {os.path.join(REPO, 'build', 'apps')}, in the build "
                    "the package was installed from, or on PATH; build the apps (cmake --build build) or pass --bin")


def app(bin_dir, flow):
    return os.path.join(bin_dir, f"suspflow-{flow}")


_features = {}


def app_features(bin_dir):
    """Which of the options --check, --resume and --retune the app has (read from its --help),
    so the tools work with builds from before each of them."""
    if bin_dir not in _features:
        out = subprocess.run([app(bin_dir, "shear"), "--help"], capture_output=True, text=True,
                             env=dict(os.environ, **APP_ENV)).stdout
        _features[bin_dir] = {f for f in ("check", "resume", "retune") if f"--{f}" in out}
    return _features[bin_dir]


def _call_app(args):
    """(completed process, its last line: stderr's, else stdout's) of one app call."""
    r = subprocess.run(args, capture_output=True, text=True, env=dict(os.environ, **APP_ENV))
    lines = (r.stderr.strip() or r.stdout.strip()).splitlines()
    return r, lines[-1] if lines else f"exit {r.returncode}"


def validate_scene(bin_dir, flow, scene_path):
    """(ok, message) from the app's own validation; nothing is written. Without --check,
    --print-schedule parses, validates and builds the world, then exits before any output."""
    mode = ["--check"] if "check" in app_features(bin_dir) else ["--print-schedule"]
    r, last = _call_app([app(bin_dir, flow), scene_path, "--threads", "1", *mode])
    return r.returncode == 0, last


# ---------------------------------------------------------------- expand

def _invalid_runs(campaign, bad):
    """The refusal: one line per distinct message (told against the campaign file where the key
    came from it), with the runs it concerns; a message shared by many runs is listed once."""
    by_message = {}
    for r, m in bad:
        by_message.setdefault(m, []).append(r.id)
    lines = [f"{os.path.relpath(campaign.path)}: {len(bad)} of {len(campaign.runs)} expanded scenes are invalid; "
             "nothing written:"]
    for m, ids in by_message.items():
        runs = ids[0] if len(ids) == 1 else f"{ids[0]} and {len(ids) - 1} more"
        lines.append(f"  {runs}: {m}")
    return "\n".join(lines)


def resolve_scene(bin_dir, flow, scene_path, sets):
    """(text, None) with the scene the app makes of scene_path (None: its default scene) and the
    --set arguments, printed by its --resolve; (None, message) when the app refuses them."""
    args = [app(bin_dir, flow)] + ([scene_path] if scene_path else []) + ["--resolve"]
    for assignment in sets:
        args += ["--set", assignment]
    r, last = _call_app(args)
    return (r.stdout, None) if r.returncode == 0 else (None, last)


def _resolved_texts(campaign, bin_dir, pool):
    """{id: the run's scene as the app resolves it} and [(run, message)] for those it refuses."""
    root = campaign.root

    def one(r):
        # output.dir is informative: the runners always pass --out.
        sets = r.sets() + [f"output.dir={spec._toml_value(os.path.abspath(os.path.join(root, 'runs', r.id)))}"]
        text, message = resolve_scene(bin_dir, r.flow, r.base, sets)
        if message is not None:
            return r, None, campaign_origins.retold_override(campaign, sets, message)
        header = f"# run {r.id} of campaign {campaign.name} ({campaign.path}); resolved by suspflow-{r.flow} --resolve\n"
        return r, header + text, None

    texts, bad = {}, []
    for r, text, message in pool.map(one, campaign.runs):
        if message is None:
            texts[r.id] = text
        else:
            bad.append((r, message))
    return texts, bad


def expand(campaign, bin_dir, force=False, jobs=None):
    """Resolve every run's scene with the app (its base scene and keys, --resolve) and validate it
    (--check), then write the campaign folder. Nothing is written when any scene is invalid; the
    RootError lists every invalid run."""
    root = campaign.root
    with concurrent.futures.ThreadPoolExecutor(jobs or os.cpu_count() or 1) as pool:
        texts, bad = _resolved_texts(campaign, bin_dir, pool)
        if bad:
            raise RootError(_invalid_runs(campaign, bad))
        _check_existing(root, texts, force)
        # Validate in a staging folder outside ROOT so a refusal leaves no trace.
        stage = tempfile.mkdtemp(prefix="suspflow-campaign-")
        try:
            for r in campaign.runs:
                with open(os.path.join(stage, f"{r.id}.toml"), "w") as f:
                    f.write(texts[r.id])
            checks = list(pool.map(lambda r: (r, validate_scene(bin_dir, r.flow, os.path.join(stage, f"{r.id}.toml"))),
                                   campaign.runs))
            bad = [(r, campaign_origins.retold(campaign, texts[r.id], msg.replace(stage + os.sep, "")))
                   for r, (ok, msg) in checks if not ok]
        finally:
            shutil.rmtree(stage, ignore_errors=True)
    if bad:
        raise RootError(_invalid_runs(campaign, bad))

    for sub in ("scenes", "runs", "logs"):
        os.makedirs(os.path.join(root, sub), exist_ok=True)
    for r in campaign.runs:
        _write_if_changed(os.path.join(root, "scenes", f"{r.id}.toml"), texts[r.id])
        os.makedirs(os.path.join(root, "runs", r.id), exist_ok=True)
    rows = ["\t".join(["id", "scene", "run_dir"] + campaign.axis_keys)]
    for r in campaign.runs:
        rows.append("\t".join([r.id, f"scenes/{r.id}.toml", f"runs/{r.id}"]
                              + [_cell(r.values.get(k, "-")) for k in campaign.axis_keys]))
    _write_atomically(os.path.join(root, "manifest.tsv"), "\n".join(rows) + "\n")
    meta = {"name": campaign.name, "campaign_file": campaign.path, "bin": bin_dir, "axes": campaign.axis_keys,
            "runs": len(campaign.runs), "expanded": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    _write_atomically(os.path.join(root, "campaign.json"), json.dumps(meta, indent=1) + "\n")


def _cell(v):
    return json.dumps(v) if isinstance(v, bool) else (v if isinstance(v, str) else repr(v))


def _check_existing(root, texts, force):
    """Re-expanding may add runs; changing the scene of a run that has outputs needs --force."""
    changed = []
    for rid, text in texts.items():
        path = os.path.join(root, "scenes", f"{rid}.toml")
        run_dir = os.path.join(root, "runs", rid)
        if os.path.exists(path) and open(path).read() != text and os.path.isdir(run_dir) and os.listdir(run_dir):
            changed.append(rid)
    if changed and not force:
        raise RootError(f"{root}: the scenes of {len(changed)} runs with outputs would change "
                        f"(first: {changed[0]}); use another root, or --force to rewrite them")


def _write_if_changed(path, text):
    if not (os.path.exists(path) and open(path).read() == text):
        _write_atomically(path, text)


def _write_atomically(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


# ---------------------------------------------------------------- state

def read_meta(root):
    try:
        with open(os.path.join(root, "campaign.json")) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError):
        raise RootError(f"{root}: not an expanded campaign (no campaign.json); run "
                        "`suspflow-campaign expand CAMPAIGN.toml` first") from None


def read_manifest(root):
    path = os.path.join(root, "manifest.tsv")
    try:
        with open(path) as f:
            lines = [l.rstrip("\n").split("\t") for l in f if l.strip()]
    except OSError:
        raise RootError(f"{root}: no manifest.tsv; run `suspflow-campaign expand CAMPAIGN.toml` first") from None
    head = lines[0]
    return [dict(zip(head, l)) for l in lines[1:]]


def paths(root, rid):
    return {"scene": os.path.join(root, "scenes", f"{rid}.toml"), "run_dir": os.path.join(root, "runs", rid),
            "log": os.path.join(root, "logs", f"{rid}.log"), "status": os.path.join(root, "logs", f"{rid}.status"),
            "lock": os.path.join(root, "logs", f"{rid}.lock"),
            "retune": os.path.join(root, "logs", f"{rid}.retune")}


def last_status(root, rid):
    try:
        with open(paths(root, rid)["status"]) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError):
        return None


def write_status(root, rid, record):
    _write_atomically(paths(root, rid)["status"], json.dumps(record) + "\n")


def _held(path):
    """True while some process holds an exclusive flock on path."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return False
    except OSError:
        return True
    finally:
        os.close(fd)


def is_locked(root, rid):
    """True while some process (here or on a cluster node) is running the run: the campaign's
    own lock, or the app's lock on the run folder (a run started by hand counts too)."""
    p = paths(root, rid)
    return _held(p["lock"]) or _held(os.path.join(p["run_dir"], "run.lock"))


def state(root, rid):
    """complete | running | failed | interrupted | pending, and the last status record."""
    p = paths(root, rid)
    st = last_status(root, rid)
    if os.path.exists(os.path.join(p["run_dir"], "summary.json")):
        return "complete", st
    if is_locked(root, rid):
        return "running", st
    if st is None:
        return "pending", st
    return ("interrupted" if resumable(st["exit"]) else "failed"), st


def to_run(root, rows, retry_failed):
    """The ids a new `run`/`slurm` should start: everything not complete nor running, except
    the runs whose last attempt failed (exit 2, 3, 4, ...) unless retry_failed."""
    ids, skipped_failed = [], []
    for row in rows:
        s, _ = state(root, row["id"])
        if s in ("pending", "interrupted") or (s == "failed" and retry_failed):
            ids.append(row["id"])
        elif s == "failed":
            skipped_failed.append(row["id"])
    return ids, skipped_failed

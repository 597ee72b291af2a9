"""campaign_archive: keep the results of finished runs where they outlive the campaign folder.

A campaign folder holds checkpoints and logs (megabytes per run) next to the results; when
the machine that ran it goes away, so do the results. `archive ROOT DEST` copies, for every
complete run, only what the analysis and the figures read, into DEST/<id>/:

    summary.json, scene.toml          the run's means and its resolved scene
    configuration.txt                 the configuration it started from, where it had one
    contact_angles.tsv                g_c(theta)
    pair_distribution_lab.tsv.gz      g(r1, r2) in both frames, compressed (240 x 240 bins)
    pair_distribution_principal.tsv.gz
    timeseries.tsv.gz                 every output row, compressed: what the half-window test
                                      (stationarity.py) and a look at the transient need
    campaign_scene.toml               ROOT/scenes/<id>.toml, what `run` started

Checkpoints and logs stay behind. DEST is itself a folder of run folders: suspflow-analyze and figures.py
read it as they read ROOT/runs (they open name.tsv.gz where name.tsv is absent). `restore ROOT SRC`
puts archived runs back into a freshly expanded ROOT, so that `run` skips them, but only
runs whose archived scene.toml (what the run used, every key) is the scene ROOT would run
(ROOT/scenes/<id>.toml, which the app resolved), compared key by key, output.dir aside, and any
keys the caller names as not changing the results; otherwise nothing is restored and the first
mismatch is named, with the keys that differ. SRC may also hold stopped runs kept by `keep`
(campaign_keep: a checkpoint, no summary); restore puts them back under the same comparison,
and `run` resumes them. A stopped run that differs from ROOT's scene in ignored keys of
[numerics] is marked (ROOT/logs/<id>.retune) and resumes with --retune, under ROOT's
numerics; one that differs in an ignored key elsewhere is refused, since its checkpoint
resumes only under its own physics.
"""
import gzip
import os
import shutil
import tomllib

from . import campaign_keep
from . import campaign_root as cr

# configuration.txt: the run folder's copy of a configuration file the run started from.
RUN_CONFIGURATION = "configuration.txt"
PLAIN = ("scene.toml", "contact_angles.tsv", RUN_CONFIGURATION)
COMPRESSED = ("pair_distribution_lab.tsv", "pair_distribution_principal.tsv", "timeseries.tsv")
CAMPAIGN_SCENE = "campaign_scene.toml"
# Scene keys that runs of older builds do not write, with the value those builds ran with: an
# archived scene without them is the same scene as one with these values.
KEYS_ADDED_LATER = {("physics", "friction"): "coulomb", ("physics", "critical_load"): 1.0,
                    ("physics", "max_tangential_force"): 1.0, ("physics", "cohesion"): 0.0,
                    ("physics", "mu_rolling"): 0.0, ("physics", "kr"): "kt",
                    ("physics", "mu_twisting"): 0.0, ("physics", "kw"): "kt"}


def _copy_atomically(src, dst, compress=False, decompress=False):
    """Copy src to dst through a temporary file; gzip (with no time stamp, so the same file
    compresses to the same bytes) or gunzip on the way."""
    tmp = dst + ".tmp"
    with (gzip.open(src, "rb") if decompress else open(src, "rb")) as fin, open(tmp, "wb") as raw:
        with (gzip.GzipFile(fileobj=raw, mode="wb", mtime=0, filename="") if compress else raw) as fout:
            shutil.copyfileobj(fin, fout)
    os.replace(tmp, dst)


def _comparable_scene(path, ignore=()):
    """The scene as a dict without output.dir (the only key that names the folder) and
    without the dotted keys in ignore ("numerics.skin")."""
    try:
        with open(path, "rb") as f:
            scene = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise cr.RootError(f"{path}: cannot read the scene: {e}") from None
    for (table, key), value in KEYS_ADDED_LATER.items():
        if isinstance(scene.get(table), dict):
            scene[table].setdefault(key, value)
    # physics.lub_cutoff: the builds before it had the sharp cutoff, which "auto" is without
    # Brownian forces (physics.md 4.2); with them it reads "sharp", another scene than "auto".
    physics = scene.get("physics")
    if isinstance(physics, dict) and "lub_cutoff" not in physics:
        physics["lub_cutoff"] = "sharp" if physics.get("brownian") is True else "auto"
    for dotted in ("output.dir",) + tuple(ignore):
        *tables, key = dotted.split(".")
        table = scene
        for name in tables:
            table = table.get(name, {}) if isinstance(table, dict) else {}
        if isinstance(table, dict):
            table.pop(key, None)
    return scene


def _same_configuration_file(archived, old, new):
    """A run records the configuration it started from as its folder's copy; where the archive
    holds that copy with the bytes of the file the new scene names, the two name the same start."""
    copy = os.path.join(archived, RUN_CONFIGURATION)
    old_config = old.get("particles", {}).get("config")
    new_config = new.get("particles", {}).get("config")
    if old_config != RUN_CONFIGURATION or not isinstance(new_config, str) or not os.path.exists(copy):
        return
    try:
        with open(copy, "rb") as a, open(new_config, "rb") as b:
            if a.read() == b.read():
                old["particles"]["config"] = new_config
    except OSError:
        pass


def differences(a, b, prefix=""):
    """The dotted keys (in sorted order) whose values differ between two scene dicts; a key one
    of them lacks differs."""
    out = []
    for key in sorted(set(a) | set(b)):
        name = prefix + key
        va, vb = a.get(key), b.get(key)
        if isinstance(va, dict) and isinstance(vb, dict):
            out += differences(va, vb, name + ".")
        elif va != vb:
            out.append(name)
    return out


def archive(root, dest):
    """Copy the results of every complete run of ROOT not yet in DEST; returns (copied, kept)."""
    rows = cr.read_manifest(root)
    os.makedirs(dest, exist_ok=True)
    copied = kept = 0
    for row in rows:
        rid = row["id"]
        state, _ = cr.state(root, rid)
        if state != "complete":
            continue
        run_dir = cr.paths(root, rid)["run_dir"]
        target = os.path.join(dest, rid)
        summary = os.path.join(run_dir, "summary.json")
        if os.path.exists(os.path.join(target, "summary.json")) and \
                open(os.path.join(target, "summary.json"), "rb").read() == open(summary, "rb").read():
            kept += 1
            continue
        os.makedirs(target, exist_ok=True)
        # summary.json last: an archived folder with a summary is complete.
        for name in PLAIN + COMPRESSED:
            if os.path.exists(os.path.join(run_dir, name)):
                gz = ".gz" if name in COMPRESSED else ""
                _copy_atomically(os.path.join(run_dir, name), os.path.join(target, name + gz), compress=bool(gz))
        _copy_atomically(cr.paths(root, rid)["scene"], os.path.join(target, CAMPAIGN_SCENE))
        _copy_atomically(summary, os.path.join(target, "summary.json"))
        copied += 1
    return copied, kept


def _ignored_differences(src, root, rid):
    """The keys, among those the comparison ignored, in which a kept run's scene differs from ROOT's."""
    old = _comparable_scene(os.path.join(src, rid, "scene.toml"))
    new = _comparable_scene(cr.paths(root, rid)["scene"])
    _same_configuration_file(os.path.join(src, rid), old, new)
    return differences(old, new)


def _mark_retune(root, rid, keys):
    """A kept run put back under other [numerics] resumes with --retune (run-one reads the mark,
    which names the keys); put back under the same scene it resumes plainly."""
    mark = cr.paths(root, rid)["retune"]
    if keys:
        os.makedirs(os.path.dirname(mark), exist_ok=True)
        with open(mark, "w") as f:
            f.write("\n".join(keys) + "\n")
    elif os.path.exists(mark):
        os.remove(mark)


def restore(root, src, ignore=()):
    """Put archived and kept runs of SRC into ROOT's run folders (runs not complete there only),
    their scenes compared without the dotted keys in ignore; returns (restored, kept runs put
    back to resume, those of them that resume under ROOT's numerics, already complete or further
    along in ROOT, runs of SRC that ROOT does not have)."""
    rows = {row["id"]: row for row in cr.read_manifest(root)}
    if not os.path.isdir(src):
        raise cr.RootError(f"{src}: no such archive folder")
    archived = sorted(d for d in os.listdir(src) if os.path.exists(os.path.join(src, d, "summary.json"))
                      or campaign_keep.is_kept_run(os.path.join(src, d)))
    unknown = [rid for rid in archived if rid not in rows]
    mismatched = []
    todo = []
    retune = {}   # kept runs: the ignored keys in which their scene differs from ROOT's
    for rid in archived:
        if rid not in rows:
            continue
        old = _comparable_scene(os.path.join(src, rid, "scene.toml"), ignore)
        new = _comparable_scene(cr.paths(root, rid)["scene"], ignore)
        _same_configuration_file(os.path.join(src, rid), old, new)
        if old != new:
            mismatched.append((rid, differences(old, new)))
        else:
            todo.append(rid)
            if campaign_keep.is_kept_run(os.path.join(src, rid)):
                retune[rid] = _ignored_differences(src, root, rid)
    if mismatched:
        rid, keys = mismatched[0]
        named = f"key {keys[0]}" if len(keys) == 1 else f"keys {', '.join(keys)}"
        raise cr.RootError(f"{src}: the scenes of {len(mismatched)} archived runs differ from those of {root} "
                           f"(first: {rid}, {named}); nothing restored. Expand the campaign file they came "
                           "from, restore into another root, or --ignore KEY where the key does not change "
                           "the results")
    physics = [(rid, [k for k in keys if not k.startswith("numerics.")]) for rid, keys in retune.items()]
    physics = [(rid, keys) for rid, keys in physics if keys]
    if physics:
        rid, keys = physics[0]
        raise cr.RootError(f"{src}: the stopped run {rid} differs from {root} in key {keys[0]}, and a "
                           "checkpoint resumes only under its own scene but [numerics]; nothing restored. "
                           "Leave --ignore to the keys of [numerics], or restore into another root")
    restored = resumable = retuned = complete = 0
    for rid in todo:
        state, _ = cr.state(root, rid)
        if state == "complete":
            complete += 1
            continue
        if state == "running":
            raise cr.RootError(f"{root}: run {rid} is running; stop the campaign before restoring")
        run_dir = cr.paths(root, rid)["run_dir"]
        if campaign_keep.is_kept_run(os.path.join(src, rid)):
            if campaign_keep.put_back(os.path.join(src, rid), run_dir):
                resumable += 1
                retuned += bool(retune[rid])
                _mark_retune(root, rid, retune[rid])
            else:
                complete += 1
            continue
        shutil.rmtree(run_dir, ignore_errors=True)   # an unfinished attempt: the archive replaces it
        os.makedirs(run_dir)
        for name in PLAIN + COMPRESSED:
            gz = ".gz" if name in COMPRESSED else ""
            if os.path.exists(os.path.join(src, rid, name + gz)):
                _copy_atomically(os.path.join(src, rid, name + gz), os.path.join(run_dir, name), decompress=bool(gz))
        _copy_atomically(os.path.join(src, rid, "summary.json"), os.path.join(run_dir, "summary.json"))
        restored += 1
    return restored, resumable, retuned, complete, unknown

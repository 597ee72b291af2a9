"""campaign_archive: keep the results of finished runs where they outlive the campaign folder.

A campaign folder holds checkpoints and logs (megabytes per run) next to the results; when
the machine that ran it goes away, so do the results. `archive ROOT DEST` copies, for every
complete run, only what the analysis and the figures read, into DEST/<id>/:

    summary.json, scene.toml          the run's means and its resolved scene
    contact_angles.tsv                g_c(theta)
    pair_distribution_lab.tsv.gz      g(r1, r2) in both frames, compressed (240 x 240 bins)
    pair_distribution_principal.tsv.gz
    campaign_scene.toml               ROOT/scenes/<id>.toml, what `run` started

The time series stays behind (summary.json has its averages): about 120 kB per run, small
enough to commit. DEST is itself a folder of run folders: suspflow-analyze and figures.py
read it as they read ROOT/runs (they open name.tsv.gz where name.tsv is absent). `restore ROOT SRC`
puts archived runs back into a freshly expanded ROOT, so that `run` skips them, but only
runs whose archived campaign scene is the scene ROOT would run (compared key by key,
output.dir aside, and any keys the caller names as not changing the results, e.g. a key added
to the scenes after the runs were archived); otherwise nothing is restored and the first
mismatch is named, with the first key that differs.
"""
import gzip
import os
import shutil
import tomllib

from . import campaign_root as cr

PLAIN = ("scene.toml", "contact_angles.tsv")
COMPRESSED = ("pair_distribution_lab.tsv", "pair_distribution_principal.tsv")
CAMPAIGN_SCENE = "campaign_scene.toml"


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
    for dotted in ("output.dir",) + tuple(ignore):
        *tables, key = dotted.split(".")
        table = scene
        for name in tables:
            table = table.get(name, {}) if isinstance(table, dict) else {}
        if isinstance(table, dict):
            table.pop(key, None)
    return scene


def first_difference(a, b, prefix=""):
    """The first dotted key (in sorted order) whose value differs between two scene dicts."""
    for key in sorted(set(a) | set(b)):
        name = prefix + key
        va, vb = a.get(key), b.get(key)
        if isinstance(va, dict) and isinstance(vb, dict):
            inner = first_difference(va, vb, name + ".")
            if inner:
                return inner
        elif va != vb:
            return name
    return None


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


def restore(root, src, ignore=()):
    """Put archived runs of SRC into ROOT's run folders (runs not complete there only), their
    scenes compared without the dotted keys in ignore; returns (restored, already complete,
    archived runs that ROOT does not have)."""
    rows = {row["id"]: row for row in cr.read_manifest(root)}
    if not os.path.isdir(src):
        raise cr.RootError(f"{src}: no such archive folder")
    archived = sorted(d for d in os.listdir(src) if os.path.exists(os.path.join(src, d, "summary.json")))
    unknown = [rid for rid in archived if rid not in rows]
    mismatched = []
    todo = []
    for rid in archived:
        if rid not in rows:
            continue
        old = _comparable_scene(os.path.join(src, rid, CAMPAIGN_SCENE), ignore)
        new = _comparable_scene(cr.paths(root, rid)["scene"], ignore)
        if old != new:
            mismatched.append((rid, first_difference(old, new)))
        else:
            todo.append(rid)
    if mismatched:
        rid, key = mismatched[0]
        raise cr.RootError(f"{src}: the scenes of {len(mismatched)} archived runs differ from those of {root} "
                           f"(first: {rid}, key {key}); nothing restored. Expand the campaign file they came "
                           "from, restore into another root, or --ignore KEY where the key does not change "
                           "the results")
    restored = complete = 0
    for rid in todo:
        state, _ = cr.state(root, rid)
        if state == "complete":
            complete += 1
            continue
        if state == "running":
            raise cr.RootError(f"{root}: run {rid} is running; stop the campaign before restoring")
        run_dir = cr.paths(root, rid)["run_dir"]
        shutil.rmtree(run_dir, ignore_errors=True)   # an unfinished attempt: the archive replaces it
        os.makedirs(run_dir)
        for name in PLAIN + COMPRESSED:
            gz = ".gz" if name in COMPRESSED else ""
            if os.path.exists(os.path.join(src, rid, name + gz)):
                _copy_atomically(os.path.join(src, rid, name + gz), os.path.join(run_dir, name), decompress=bool(gz))
        _copy_atomically(os.path.join(src, rid, "summary.json"), os.path.join(run_dir, "summary.json"))
        restored += 1
    return restored, complete, unknown

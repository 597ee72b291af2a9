"""campaign_keep: stopped runs carried from one machine to the next.

A thickened run can take longer than a machine is held. `keep ROOT DEST` copies every run of
ROOT that has a checkpoint but is neither complete nor running into DEST/<id>/: its folder as
the run left it, less the app's lock and the previous checkpoint (a resume reads the latest
one only), written through DEST/<id>.tmp so that a folder in DEST is always whole. A kept copy
is replaced only by a run that has got further (its time series reaches a larger strain), and
removed once the run is complete in ROOT (its results are there, for `archive`).
`restore ROOT SRC` (campaign_archive) puts kept runs back into a freshly expanded ROOT, where
`run` resumes them from their checkpoints.
"""
import os
import shutil

from . import campaign_root as cr

CHECKPOINT = "checkpoint.bin"
LEFT_BEHIND = ("run.lock", "checkpoint.prev.bin")


def is_kept_run(folder):
    """A folder of a stopped run: a checkpoint, no summary."""
    return os.path.exists(os.path.join(folder, CHECKPOINT)) and \
        not os.path.exists(os.path.join(folder, "summary.json"))


def strain_reached(folder):
    """The strain of the last row of the folder's time series (-1 without one)."""
    try:
        with open(os.path.join(folder, "timeseries.tsv"), "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 65536))
            lines = [l for l in f.read().decode(errors="replace").splitlines() if l and not l.startswith("#")]
    except OSError:
        return -1.0
    try:
        return float(lines[-1].split("\t")[0])
    except (IndexError, ValueError):
        return -1.0   # a header only, or no rows yet


def _copy_folder(src, dst):
    tmp = dst + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(src, tmp, ignore=lambda _dir, names: [n for n in names if n in LEFT_BEHIND])
    shutil.rmtree(dst, ignore_errors=True)
    os.replace(tmp, dst)


def keep(root, dest):
    """Copy ROOT's stopped runs to DEST; returns (kept, unchanged, removed as complete)."""
    rows = cr.read_manifest(root)
    os.makedirs(dest, exist_ok=True)
    kept = unchanged = removed = 0
    for row in rows:
        rid = row["id"]
        run_dir = cr.paths(root, rid)["run_dir"]
        target = os.path.join(dest, rid)
        state, _ = cr.state(root, rid)
        if state == "complete":
            if is_kept_run(target):
                shutil.rmtree(target)
                removed += 1
            continue
        if state == "running" or not is_kept_run(run_dir):
            continue
        if is_kept_run(target) and strain_reached(target) >= strain_reached(run_dir):
            unchanged += 1
            continue
        _copy_folder(run_dir, target)
        kept += 1
    return kept, unchanged, removed


def put_back(kept_folder, run_dir):
    """Replace an unfinished ROOT run folder with a kept copy unless the run got further here;
    True when it was put back."""
    if strain_reached(run_dir) > strain_reached(kept_folder):
        return False
    _copy_folder(kept_folder, run_dir)
    return True

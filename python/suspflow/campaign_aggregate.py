"""campaign_aggregate: the ensemble table and the figures of a campaign, made by the
existing tools (scripts/suspflow-analyze, scripts/figures.py) from its run folders.

The analysis groups runs by (flow, phi, size_ratio, rate, n). A campaign may sweep other
keys too (physics.mu, ...): its runs are split by those values first, one table and one
set of figures per split, and the tables joined with those keys as leading columns.
Failed runs enter as failures; runs not yet finished (pending, interrupted, running) are
left out and counted on the terminal.
"""
import os
import shutil
import subprocess

from . import campaign_root as cr

from . import commands
# Keys the analysis itself groups by (besides the seed, which is averaged over).
ANALYSIS_KEYS = {"run.flow", "run.rate", "particles.generator.phi", "particles.generator.size_ratio",
                 "particles.generator.n", "particles.generator.seed"}


def _stub(out, root, rid):
    """A folder with the resolved scene only: how the analysis recognises a failed run."""
    folder = os.path.join(out, "failed", rid)
    os.makedirs(folder, exist_ok=True)
    shutil.copyfile(cr.paths(root, rid)["scene"], os.path.join(folder, "scene.toml"))
    return folder


def _tool(cmd, what):
    r = subprocess.run(cmd, capture_output=True, text=True, env=dict(commands.environment(), MPLBACKEND="Agg"))
    if r.returncode != 0:
        raise cr.RootError(f"{what} failed: {r.stderr.strip() or r.stdout.strip()}")
    return r


def aggregate(root, out=None):
    """Write OUT/table.tsv (+ table.json) and OUT/figures/ (or OUT/<split>/...); returns OUT."""
    out = out or os.path.join(root, "aggregate")
    rows = cr.read_manifest(root)
    extra = [k for k in cr.read_meta(root)["axes"] if k not in ANALYSIS_KEYS]
    if os.path.isdir(os.path.join(out, "failed")):
        shutil.rmtree(os.path.join(out, "failed"))  # stubs are remade from the current state
    splits, counts = {}, {}
    for r in rows:
        s, _ = cr.state(root, r["id"])
        counts[s] = counts.get(s, 0) + 1
        if s == "complete":
            folder = cr.paths(root, r["id"])["run_dir"]
        elif s == "failed":
            folder = _stub(out, root, r["id"])
        else:
            continue
        splits.setdefault(tuple(r.get(k, "-") for k in extra), []).append(folder)
    print(f"campaign {root}: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
          + ("" if counts.get("complete", 0) + counts.get("failed", 0) == len(rows)
             else " (runs not finished are not in the table)"))
    if not splits:
        raise cr.RootError(f"{root}: no run has finished yet; nothing to aggregate")
    os.makedirs(out, exist_ok=True)
    tables = []
    for values, folders in sorted(splits.items()):
        # A group without the axis keeps the base scene's value: "<key>_base".
        name = "_".join(f"{k.split('.')[-1]}{'_base' if v == '-' else v}" for k, v in zip(extra, values))
        where = os.path.join(out, name) if extra else out
        os.makedirs(where, exist_ok=True)
        table = os.path.join(where, "table.tsv")
        r = _tool([*commands.tool("analyze_cli"), "--out", table, "--json", os.path.join(where, "table.json"), *folders],
                  "suspflow-analyze")
        print((f"\n{name}:\n" if extra else "") + r.stdout.strip())
        _tool([*commands.tool("figures"), "--out", os.path.join(where, "figures"), *folders], "figures.py")
        tables.append((values, table))
    if extra:
        _join(tables, extra, os.path.join(out, "table.tsv"))
    figures = os.path.join(out, "*", "figures") if extra else os.path.join(out, "figures")
    print(f"table: {os.path.join(out, 'table.tsv')}; figures: {figures}")
    return out


def _join(tables, extra, path):
    """One table over the splits: the split keys as leading columns; the union of columns."""
    parts = []
    for values, table in tables:
        with open(table) as f:
            lines = [l.rstrip("\n").split("\t") for l in f if l.strip()]
        parts.append((values, lines[0], lines[1:]))
    header = []
    for _, head, _ in parts:
        header += [h for h in head if h not in header]
    with open(path, "w") as f:
        f.write("\t".join(extra + header) + "\n")
        for values, head, body in parts:
            for line in body:
                cells = dict(zip(head, line))
                f.write("\t".join(list(values) + [cells.get(h, "n/a") for h in header]) + "\n")

#!/usr/bin/python3
"""docs/outputs.md against what the apps write: a shear run from a configuration file, a
generated stress-controlled extension run with snapshots, a mixed-flow run and a shear sequence of
a rate and a stress stage; every file of their folders, every column of
timeseries.tsv and every key of summary.json is listed in the page, and everything the page
lists is written by one of the runs (the checkpoints, removed when a run completes, excepted).

    /usr/bin/python3 tests/python/test_outputs_documented.py BUILD_DIR
"""
import json
import os
import re
import subprocess
import sys
import tempfile

BUILD = sys.argv[1]
DOC = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "docs", "outputs.md")
ENV = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
# Files a complete folder of the apps does not hold: the previous checkpoint (removed at the end)
# and the state a Python run from a stepped simulation starts from.
ONLY_WHILE_RUNNING = {"checkpoint.prev.bin", "start.bin"}
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checklist import check, failures  # noqa: E402


def documented(section):
    """The backticked names in the first cell of each table row under '## section'."""
    with open(DOC) as f:
        text = f.read()
    body = text.split(f"\n## {section}\n", 1)[1].split("\n## ", 1)[0]
    names = set()
    for line in body.splitlines():
        if line.startswith("| `"):
            names.update(re.findall(r"`([^`]+)`", line.split("|")[1]))
    return names


def run(app, out, *args, strain=True):
    length = ["--strain", "0.04", "--set", "output.transient=0.02"] if strain else []
    r = subprocess.run([os.path.join(BUILD, "apps", app), *args, *length, "--threads", "1", "--out", out],
                       env=ENV, capture_output=True, text=True)
    check(r.returncode == 0, f"{app} {' '.join(args)}: exit {r.returncode} {r.stderr[-300:]}")
    return out


with tempfile.TemporaryDirectory() as tmp:
    conf = os.path.join(tmp, "conf.txt")
    subprocess.run([os.path.join(BUILD, "apps", "suspflow-init"), "--n", "100", "--phi", "0.5", "--size-ratio", "1.4",
                    "--out", conf], env=ENV, capture_output=True, check=True)
    folders = [run("suspflow-shear", os.path.join(tmp, "shear"), "--config", conf),
               run("suspflow-extension", os.path.join(tmp, "extension"), "--stress", "0.05",
                   "--set", "particles.generator.n=100",
                   "--set", "particles.generator.aspect=[1,1,1]", "--set", "output.snapshot_interval=0.02",
                   "--set", "output.gsd=true"),
               run("suspflow-mixed", os.path.join(tmp, "mixed"), "--beta3", "0.5", "--set", "particles.generator.n=100",
                   "--set", "particles.generator.aspect=[1,1,1]")]
    sequence = os.path.join(tmp, "sequence.toml")
    with open(sequence, "w") as f:
        f.write('[run]\nflow = "shear"\n\n[[run.stage]]\nrate = 0.05\nstrain = 0.02\n\n[[run.stage]]\n'
                'stress = 0.1\nstrain = 0.02\n\n[particles.generator]\nn = 100\naspect = [1, 1, 1]\n')
    folders.append(run("suspflow-shear", os.path.join(tmp, "sequence"), sequence, strain=False))

    files, columns, keys = set(), set(), set()
    for folder in folders:
        here = set(os.listdir(folder))
        files |= here
        check(here <= documented("The run folder"),
              f"{os.path.basename(folder)}: every file is documented: {sorted(here - documented('The run folder')) or 'yes'}")
        with open(os.path.join(folder, "timeseries.tsv")) as f:
            header = next(l for l in f if not l.startswith("#")).rstrip("\n").split("\t")
        columns |= set(header)
        check(set(header) <= documented("timeseries.tsv"),
              f"{os.path.basename(folder)}: every column is documented: "
              f"{sorted(set(header) - documented('timeseries.tsv')) or 'yes'}")
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
        keys |= set(summary)
        for stage in summary.get("stages", []):   # each stage's keys are the page's too
            keys |= set(stage)
            check(set(stage) <= documented("summary.json"),
                  f"{os.path.basename(folder)}: every stage key is documented: "
                  f"{sorted(set(stage) - documented('summary.json')) or 'yes'}")
        check(set(summary) <= documented("summary.json"),
              f"{os.path.basename(folder)}: every summary key is documented: "
              f"{sorted(set(summary) - documented('summary.json')) or 'yes'}")
        averaged = {k for k, v in summary.items() if isinstance(v, dict)}
        check(averaged <= set(header), f"{os.path.basename(folder)}: every averaged key is a column of the same name: "
                                       f"{sorted(averaged - set(header)) or 'yes'}")

    check(documented("The run folder") - ONLY_WHILE_RUNNING <= files,
          f"every documented file is written: {sorted(documented('The run folder') - ONLY_WHILE_RUNNING - files) or 'yes'}")
    check(documented("timeseries.tsv") <= columns,
          f"every documented column is written: {sorted(documented('timeseries.tsv') - columns) or 'yes'}")
    check(documented("summary.json") <= keys,
          f"every documented summary key is written: {sorted(documented('summary.json') - keys) or 'yes'}")

sys.exit(1 if failures else 0)

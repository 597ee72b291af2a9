#!/usr/bin/python3
"""The suspflow package installs offline into a venv and works from there (docs/python.md).

    /usr/bin/python3 tests/python/test_package_install.py BUILD_DIR

A venv made from Debian's interpreter with --system-site-packages takes `pip install
--no-index --no-build-isolation BUILD_DIR/python`; its console scripts suspflow-campaign,
suspflow-analyze, suspflow-figures and suspflow-export answer --help; suspflow-analyze reads the
stored run folders; the installed suspflow-campaign finds the apps of the build it came from
without --bin; the install adds nothing to the tree it installs from; and, from outside the source tree, the installed package imports (its engine
too) and runs a scene into a run folder.
"""
import json
import os
import subprocess
import sys
import tempfile

BUILD = os.path.abspath(sys.argv[1])
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checklist import check, failures  # noqa: E402

ENV = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
ENV.update(OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg")


def tree_listing(top):
    return {os.path.relpath(os.path.join(d, name), top) for d, dirs, files in os.walk(top) for name in dirs + files}


def run(*cmd, cwd=None):
    return subprocess.run(list(cmd), env=ENV, cwd=cwd, capture_output=True, text=True)


with tempfile.TemporaryDirectory() as tmp:
    venv = os.path.join(tmp, "venv")
    r = run("/usr/bin/python3", "-m", "venv", "--system-site-packages", venv)
    check(r.returncode == 0, f"a venv from Debian's interpreter: {r.stderr[-300:]}")
    tree = os.path.join(BUILD, "python")
    before = tree_listing(tree)
    pip = run(os.path.join(venv, "bin", "pip"), "install", "--no-index", "--no-build-isolation", "--quiet", tree, cwd=tmp)
    check(pip.returncode == 0, "pip installs the package offline" + ("" if pip.returncode == 0 else ": " + pip.stderr[-600:]))
    added = sorted(tree_listing(tree) - before)
    check(not added, f"the install leaves the tree it installs from as it was: {added[:3]}")
    for tool in ("suspflow-campaign", "suspflow-analyze", "suspflow-figures", "suspflow-export"):
        h = run(os.path.join(venv, "bin", tool), "--help", cwd=tmp)
        check(h.returncode == 0 and "usage" in h.stdout, f"{tool} --help from the venv" +
              ("" if h.returncode == 0 else ": " + h.stderr[-300:]))
    a = run(os.path.join(venv, "bin", "suspflow-analyze"), os.path.join(ROOT, "tests", "data", "runs"), cwd=tmp)
    check(a.returncode == 0 and "kappa" in a.stdout, "the installed suspflow-analyze reads stored run folders" +
          ("" if a.returncode == 0 else ": " + a.stderr[-300:]))
    # The installed suspflow-campaign finds the apps of the build it came from, without --bin.
    smoke = os.path.join(tmp, "smoke")
    e = run(os.path.join(venv, "bin", "suspflow-campaign"), "expand", os.path.join(ROOT, "campaigns", "smoke.toml"),
            "--root", smoke, cwd=tmp)
    meta = os.path.join(smoke, "campaign.json")
    found = json.load(open(meta)).get("bin") if os.path.exists(meta) else None
    check(e.returncode == 0 and found == os.path.join(BUILD, "apps"),
          f"the installed suspflow-campaign finds the build's apps without --bin: {found} {e.stderr[-300:]}")
    code = ("import suspflow, os\n"
            "assert os.path.dirname(suspflow.__file__).startswith(os.environ['VENV']), suspflow.__file__\n"
            "sim = suspflow.Simulation({'run': {'flow': 'shear', 'rate': 0.05, 'strain': 0.02},\n"
            "    'particles': {'generator': {'n': 100, 'aspect': [1, 1, 1]}}, 'numerics': {'threads': 1},\n"
            "    'output': {'dir': 'installed_run'}})\n"
            "print(sim.run()['status'], len(suspflow.read_timeseries('installed_run')['kappa']))\n")
    ENV["VENV"] = venv
    p = run(os.path.join(venv, "bin", "python"), "-c", code, cwd=tmp)
    check(p.returncode == 0 and p.stdout.split() == ["complete", "3"],
          f"the installed package runs a scene from outside the source tree: {p.stdout.strip()} {p.stderr[-400:]}")

sys.exit(1 if failures else 0)

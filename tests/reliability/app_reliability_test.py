#!/usr/bin/python3
"""The apps under signals, kill -9, a second run into the same folder, and thread counts.

  app_reliability_test.py BUILD_DIR signals      SIGINT, SIGTERM, SIGUSR1: exit 75, checkpoint, resume
  app_reliability_test.py BUILD_DIR kill9        20 kill -9 at random moments, each followed by --resume
  app_reliability_test.py BUILD_DIR refuse       a non-empty run folder needs --overwrite or --resume
  app_reliability_test.py BUILD_DIR determinism  1 and 2 threads, repeated: the same bytes (>= 2000 steps)

Every interrupted run must end with the same time series, snapshots, microstructure and summary
(wall time aside) as the run left alone.  SUSPFLOW_TEST_SEED repeats the random moments.
"""
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

BUILD, WHAT = sys.argv[1], sys.argv[2]
APPS = {"shear": os.path.join(BUILD, "apps", "suspflow-shear"),
        "extension": os.path.join(BUILD, "apps", "suspflow-extension")}
SCENE = ["--set", "particles.generator.n=100", "--set", "particles.generator.aspect=[1,1,1]",
         "--set", "numerics.disp_max=4e-3", "--set", "output.checkpoint_interval=0.02",
         "--set", "output.snapshot_interval=0.05", "--rate", "0.05"]
COMPARED = ["timeseries.tsv", "snapshots.xyz", "pair_distribution_lab.tsv",
            "pair_distribution_principal.tsv", "contact_angles.tsv"]
ENV = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
seed = int(os.environ.get("SUSPFLOW_TEST_SEED", random.SystemRandom().randrange(1 << 30)))
rng = random.Random(seed)
print(f"seed {seed} (SUSPFLOW_TEST_SEED repeats it)")
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def command(flow, out, strain, *extra):
    return [APPS[flow], *SCENE, "--strain", str(strain), "--out", out, *extra]


def run(flow, out, strain, *extra):
    return subprocess.run(command(flow, out, strain, *extra), env=ENV, capture_output=True, text=True)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def summary_lines(folder):
    return [l for l in read(os.path.join(folder, "summary.json")).decode().splitlines() if "wall_seconds" not in l]


def same_outputs(a, b):
    diff = [f for f in COMPARED if read(os.path.join(a, f)) != read(os.path.join(b, f))]
    if summary_lines(a) != summary_lines(b):
        diff.append("summary.json")
    return diff


def series_is_readable(folder):
    """Every line but the last complete with the header's field count; the last may be torn
    only if it lacks its newline (what the Python reader tolerates and reports)."""
    text = read(os.path.join(folder, "timeseries.tsv")).decode()
    lines = text.split("\n")
    torn = lines[-1] != ""
    rows = [l for l in lines[:-1] if not l.startswith("#")]
    fields = len(rows[0].split("\t")) if rows else 0
    return all(len(r.split("\t")) == fields for r in rows), torn


def reference(flow, strain, root):
    out = os.path.join(root, f"{flow}_reference")
    start = time.monotonic()
    r = run(flow, out, strain)
    check(r.returncode == 0, f"{flow}: the uninterrupted run completes (rc {r.returncode}) {r.stderr[-300:]}")
    reference.seconds = time.monotonic() - start
    return out


def wait_for_the_loop(out, p, timeout=60):
    """Until the run has written its first time-series row (the step loop has begun) or ended."""
    deadline = time.monotonic() + timeout
    while p.poll() is None and time.monotonic() < deadline and \
            not os.path.exists(os.path.join(out, "timeseries.tsv")):
        time.sleep(0.01)


def test_signals(root):
    for flow, strain in (("shear", 0.5), ("extension", 0.5)):
        ref = reference(flow, strain, root)
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGUSR1):
            out = os.path.join(root, f"{flow}_{sig.name}")
            p = subprocess.Popen(command(flow, out, strain), env=ENV, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
            # A random moment inside the step loop: the run as a whole takes reference.seconds
            # (under 2 s on a quiet machine), so a fixed delay could miss it.
            wait_for_the_loop(out, p)
            time.sleep(rng.uniform(0.05, 0.35) * reference.seconds)
            p.send_signal(sig)
            _, err = p.communicate()
            check(p.returncode == 75, f"{flow} {sig.name}: exit status 75 (got {p.returncode})")
            check(os.path.exists(os.path.join(out, "checkpoint.bin")), f"{flow} {sig.name}: checkpoint written")
            check("continue with --resume" in err, f"{flow} {sig.name}: says how to continue")
            r = run(flow, out, strain, "--resume")
            check(r.returncode == 0 and "resuming from" in r.stderr, f"{flow} {sig.name}: resumes (rc {r.returncode})")
            diff = same_outputs(ref, out)
            check(not diff, f"{flow} {sig.name}: bitwise the same outputs as uninterrupted {diff}")
            r = run(flow, out, strain, "--resume")
            check(r.returncode == 0 and "complete already" in r.stdout, f"{flow} {sig.name}: a second resume has nothing to do")


def test_kill9(root):
    flow, strain = "shear", 1.5
    ref = reference(flow, strain, root)
    out = os.path.join(root, "killed")
    kills, torn_seen = 0, 0
    extra = []
    while kills < 20:
        p = subprocess.Popen(command(flow, out, strain, *extra), env=ENV, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
        # 20 attempts of at most 0.045 of the uninterrupted run each cannot finish it.
        time.sleep(rng.uniform(0.01, 0.045) * reference.seconds)
        if p.poll() is not None:
            break   # finished before the kill
        p.kill()
        p.wait()
        kills += 1
        extra = ["--resume"]
        if os.path.exists(os.path.join(out, "timeseries.tsv")):
            whole_rows, torn = series_is_readable(out)
            torn_seen += torn
            check(whole_rows, f"kill {kills}: every complete row of timeseries.tsv has all fields")
    check(kills == 20, f"killed the run 20 times before it finished (killed {kills})")
    r = run(flow, out, strain, "--resume")
    check(r.returncode == 0, f"after {kills} kills the run resumes and completes (rc {r.returncode}) {r.stderr[-300:]}")
    diff = same_outputs(ref, out)
    check(not diff, f"after {kills} kills: bitwise the same outputs as uninterrupted {diff}")
    print(f"torn last lines seen after kills: {torn_seen}")


def test_refuse(root):
    out = os.path.join(root, "occupied")
    os.makedirs(out)
    keep = os.path.join(out, "notes.txt")
    with open(keep, "w") as f:
        f.write("mine\n")
    r = run("shear", out, 0.01)
    check(r.returncode == 2 and "not empty" in r.stderr, f"a non-empty folder is refused (rc {r.returncode})")
    check(read(keep) == b"mine\n" and sorted(os.listdir(out)) == ["notes.txt"], "nothing in it was touched")
    r = run("shear", out, 0.01, "--overwrite", "--resume")
    check(r.returncode == 2, "--overwrite with --resume is refused")
    r = run("shear", out, 0.01, "--resume")
    check(r.returncode == 0 and os.path.exists(os.path.join(out, "summary.json")),
          "--resume in a folder without a checkpoint starts the run there")
    r = run("shear", out, 0.01, "--check")
    check(r.returncode == 0 and "scene ok" in r.stdout, "--check validates without running")


def test_determinism(root):
    for flow, strain in (("shear", 1.7), ("extension", 2.0)):
        outs = []
        for k, threads in enumerate((1, 2, 2)):
            out = os.path.join(root, f"{flow}_t{threads}_{k}")
            r = run(flow, out, strain, "--threads", str(threads))
            check(r.returncode == 0, f"{flow} {threads} threads: completes (rc {r.returncode})")
            outs.append(out)
        steps = [l for l in summary_lines(outs[0]) if '"steps"' in l]
        n = int(steps[0].split(":")[1].strip(" ,")) if steps else 0
        check(n >= 2000, f"{flow}: {n} steps (at least 2000)")
        check(not same_outputs(outs[0], outs[1]), f"{flow}: 1 and 2 threads give the same bytes")
        check(not same_outputs(outs[1], outs[2]), f"{flow}: a repeated 2-thread run gives the same bytes")


root = tempfile.mkdtemp(prefix=f"suspflow_{WHAT}_")
try:
    {"signals": test_signals, "kill9": test_kill9, "refuse": test_refuse, "determinism": test_determinism}[WHAT](root)
finally:
    shutil.rmtree(root, ignore_errors=True)
if failures:
    print(f"{len(failures)} check(s) failed (seed {seed})")
    sys.exit(1)
print("all checks passed")

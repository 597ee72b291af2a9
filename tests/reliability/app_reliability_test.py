#!/usr/bin/python3
"""The apps under signals, kill -9, a second run into the same folder, and thread counts.

  app_reliability_test.py BUILD_DIR signals      SIGINT, SIGTERM, SIGUSR1: exit 75, checkpoint, resume
  app_reliability_test.py BUILD_DIR kill9        20 kill -9 at random moments, each followed by --resume
  app_reliability_test.py BUILD_DIR refuse       a non-empty run folder needs --overwrite or --resume
  app_reliability_test.py BUILD_DIR determinism  1 and 2 threads, repeated: the same bytes (>= 2000 steps)
  app_reliability_test.py BUILD_DIR determinism_mixed  the same for a mixed flow, 1 and 2 threads
  app_reliability_test.py BUILD_DIR determinism_critical_load  the critical-load law, 1 and 2 threads, three flows
  app_reliability_test.py BUILD_DIR determinism_rolling  rolling resistance, and the bounded law with cohesion, 1 and 2 threads, a mixed flow
  app_reliability_test.py BUILD_DIR lock         a second process on a running folder is refused; kill -9 leaves no lock
  app_reliability_test.py BUILD_DIR diskfull     a full disk at each output: no summary.json, then --resume completes

Every interrupted run must end with the same time series, snapshots, microstructure and summary
(wall time aside) as the run left alone.  SUSPFLOW_TEST_SEED repeats the random moments.
"""
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

BUILD, WHAT = sys.argv[1], sys.argv[2]
APPS = {"shear": os.path.join(BUILD, "apps", "suspflow-shear"),
        "extension": os.path.join(BUILD, "apps", "suspflow-extension"),
        "mixed": os.path.join(BUILD, "apps", "suspflow-mixed")}
# A coarse step (disp_max 1e-2, dt_max 1e-3, no spring bound; the springs are implicit, so stable):
# about 1000 steps per unit strain in shear, so the runs are many steps long at a small cost.
SCENE = ["--set", "particles.generator.n=100", "--set", "particles.generator.aspect=[1,1,1]",
         "--set", "numerics.disp_max=1e-2", "--set", "numerics.dt_max=1e-3", "--set", "numerics.spring_dt_bound=0",
         "--set", "output.checkpoint_interval=0.02",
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
            if sig == signal.SIGINT:
                # --check --resume reads the checkpoint as the resume would: another scene is
                # refused in one line, the same scene passes, and nothing in the folder changes.
                before = {f: read(os.path.join(out, f)) for f in os.listdir(out)}
                r = run(flow, out, strain, "--check", "--resume", "--set", "physics.mu=0.5")
                check(r.returncode == 2 and "written for another scene" in r.stderr
                      and len(r.stderr.strip().splitlines()) == 1,
                      f"{flow}: --check --resume refuses another scene's checkpoint (rc {r.returncode})")
                r = run(flow, out, strain, "--check", "--resume")
                check(r.returncode == 0 and "scene ok" in r.stdout, f"{flow}: --check --resume passes its own scene")
                check({f: read(os.path.join(out, f)) for f in os.listdir(out)} == before,
                      f"{flow}: --check left the folder as it was")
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
    check(r.returncode == 2 and "not empty" in r.stderr, "--check reports the occupied folder as a run would (rc 2)")
    r = run("shear", out, 0.01, "--check", "--resume")
    check(r.returncode == 0 and "scene ok" in r.stdout, "--check --resume validates without running")
    # An --out below a file cannot be written: --check says so, as the run would find it.
    below_a_file = os.path.join(keep, "run")
    r = run("shear", below_a_file, 0.01, "--check")
    check(r.returncode == 2 and "is not a folder" in r.stderr, f"--check refuses a folder it could not create (rc {r.returncode})")


def test_determinism(root):
    # Shear to 2.2 is about 2300 steps; extension crosses the remap at 1.925, about 2400 steps.
    for flow, strain in (("shear", 2.2), ("extension", 2.0)):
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


def test_determinism_mixed(root):
    # A mixed flow (beta3 = 0.5, its generalised cell): 1 and 2 threads, about 1400 steps, with the
    # stick-slip iteration (the default) re-solving stages: more than the two solves of a step.
    outs = []
    for threads in (1, 2):
        out = os.path.join(root, f"mixed_t{threads}")
        r = run("mixed", out, 1.2, "--beta3", "0.5", "--threads", str(threads))
        check(r.returncode == 0, f"mixed {threads} threads: completes (rc {r.returncode}) {r.stderr[-200:]}")
        outs.append(out)
    summary = json.loads(read(os.path.join(outs[0], "summary.json")))
    solves = summary["pcg_solves"] + summary["direct_solves"]
    check(solves > 2.05 * summary["steps"], f"mixed: the stick-slip iteration re-solves ({solves} solves, {summary['steps']} steps)")
    check(not same_outputs(outs[0], outs[1]), "mixed, beta3 0.5: 1 and 2 threads give the same bytes")


THREE_FLOWS = (("shear", []), ("extension", []), ("mixed", ["--beta3", "0.5"]))


def one_and_two_threads(root, flow, extra, law, name):
    """The folders of one run of `flow` under the contact law `law` on 1 and on 2 threads."""
    outs = []
    for threads in (1, 2):
        out = os.path.join(root, f"{flow}_{name.replace(' ', '_')}_t{threads}")
        r = run(flow, out, 0.4, *law, *extra, "--threads", str(threads))
        check(r.returncode == 0, f"{flow}, {name}, {threads} threads: completes (rc {r.returncode})"
              + ("" if r.returncode == 0 else " " + r.stderr[-200:]))
        outs.append(out)
    return outs


def test_determinism_rolling(root):
    # Rolling and twisting resistance (physics.md 5.8), and the bounded law with cohesion (5.6, 5.7):
    # 1 and 2 threads, the same bytes, in a mixed flow (Determinism.* checks shear and extension).
    laws = {"rolling resistance": ["--set", "physics.mu_rolling=0.1", "--set", "physics.mu_twisting=0.05"],
            "bounded law with cohesion": ["--set", 'physics.friction="bounded"', "--set",
                                          "physics.max_tangential_force=0.5", "--set", "physics.cohesion=0.5"]}
    for name, law in laws.items():
        for flow, extra in THREE_FLOWS[2:]:
            outs = one_and_two_threads(root, flow, extra, law, name)
            check(not same_outputs(outs[0], outs[1]), f"{flow}, {name}: 1 and 2 threads give the same bytes")


def test_determinism_critical_load(root):
    # The critical-load law (physics.md 5.5) with F_CL half the repulsion's F_R(0), so contacts
    # below and above it meet: 1 and 2 threads, the same bytes, in each flow.
    law = ["--set", 'physics.friction="critical-load"', "--set", "physics.critical_load=0.5"]
    for flow, extra in THREE_FLOWS:
        outs = one_and_two_threads(root, flow, extra, law, "critical load")
        lines = [l for l in read(os.path.join(outs[0], "timeseries.tsv")).decode().splitlines() if not l.startswith("#")]
        column = lines[0].split("\t").index("sliding_fraction")
        sliding = [float(l.split("\t")[column]) for l in lines[1:]]
        check(max(sliding) > 0, f"{flow}, critical load: contacts below the load or sliding are met")
        check(not same_outputs(outs[0], outs[1]), f"{flow}, critical load: 1 and 2 threads give the same bytes")


def rows_written(out):
    try:
        return sum(1 for l in read(os.path.join(out, "timeseries.tsv")).decode().splitlines() if l[:1].isdigit())
    except FileNotFoundError:
        return 0


def wait_until(condition, p, timeout=60):
    deadline = time.monotonic() + timeout
    while p.poll() is None and time.monotonic() < deadline and not condition():
        time.sleep(0.005)


def test_lock(root):
    flow, strain = "shear", 0.5
    ref = reference(flow, strain, root)
    out = os.path.join(root, "owned")
    first = subprocess.Popen(command(flow, out, strain), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    # The moment comes from the run's own progress: five rows written and a checkpoint on disk.
    wait_until(lambda: rows_written(out) >= 5 and os.path.exists(os.path.join(out, "checkpoint.bin")), first)
    check(first.poll() is None, "the first run is still running when the second starts")
    host = os.uname().nodename
    for extra in (["--resume"], ["--overwrite"]):
        scene, series = read(os.path.join(out, "scene.toml")), read(os.path.join(out, "timeseries.tsv"))
        start = time.monotonic()
        r = run(flow, out, strain, *extra)
        seconds = time.monotonic() - start
        check(r.returncode == 73, f"a second process with {extra[0]} is refused with status 73 (rc {r.returncode})")
        check(f"is in use by pid {first.pid} on {host}" in r.stderr and len(r.stderr.strip().splitlines()) == 1,
              f"{extra[0]}: one line naming the holder's pid and host: {r.stderr.strip()!r}")
        check(seconds < 5, f"{extra[0]}: refused at once ({seconds:.2f} s)")
        # The owner goes on appending; a refused process that had truncated or rewritten would
        # break the prefix.
        check(read(os.path.join(out, "scene.toml")) == scene and read(os.path.join(out, "timeseries.tsv")).startswith(series),
              f"{extra[0]}: the refused process changed nothing the first one wrote")
    first.communicate()
    check(first.returncode == 0, f"the first run completes (rc {first.returncode})")
    diff = same_outputs(ref, out)
    check(not diff, f"the owner's outputs are those of an undisturbed run {diff}")

    # kill -9 leaves the lock file (with the dead pid) but no lock.
    out = os.path.join(root, "killed")
    p = subprocess.Popen(command(flow, out, strain), env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_until(lambda: os.path.exists(os.path.join(out, "checkpoint.bin")), p)
    p.kill()
    p.wait()
    check(f"pid {p.pid}" in read(os.path.join(out, "run.lock")).decode(), "the lock file names the killed process")
    r = run(flow, out, strain, "--resume")
    check(r.returncode == 0 and "resuming from" in r.stderr, f"a lock left by kill -9 does not block --resume (rc {r.returncode})")
    diff = same_outputs(ref, out)
    check(not diff, f"resumed after kill -9: the outputs of an undisturbed run {diff}")


SKIPPED = 77   # ctest SKIP_RETURN_CODE


def last_strain(series):
    """The strain of a time series' last row (0 without one)."""
    try:
        with open(series) as f:
            rows = [line for line in f if line[:1].isdigit()]
    except OSError:
        return 0.0
    return float(rows[-1].split("\t", 1)[0]) if rows else 0.0


def mount_tmpfs(path, size):
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "suspflow_test", path],
                          capture_output=True, text=True)


def test_diskfull(root):
    """The run folder on a tmpfs of a given size: the first write that finds no space fails.
    More space only moves that write later, so a bisection over the size (to one page) finds
    every output at which a run can meet a full disk.  Each failure must exit 3 naming the file
    and the reason, leave no summary.json unless every output exists, and, once the space is
    freed, --resume must complete with the outputs of an undisturbed run."""
    flow, strain = "shear", 0.1
    # One checkpoint (at 0.05) and a g(r) larger than it, so the last outputs need more space
    # than any checkpoint did and a full disk can meet each of them.
    small = ["--set", "output.gr_range=3", "--set", "output.checkpoint_interval=0.05"]
    ref = os.path.join(root, "reference")
    r = run(flow, ref, strain, *small)
    check(r.returncode == 0, f"the undisturbed run completes (rc {r.returncode})")
    mnt = os.path.join(root, "mnt")
    os.makedirs(mnt)
    probe = mount_tmpfs(mnt, "64k")
    if probe.returncode != 0:
        print(f"skipped: cannot mount a tmpfs here ({probe.stderr.strip() or 'mount failed'}); run as root to test a full disk")
        return SKIPPED
    subprocess.run(["umount", mnt], capture_output=True)
    # checkpoint.bin is written twice: at 0.05, and as the end state after the microstructure.
    outputs = ["timeseries.tsv", "snapshots.xyz", "checkpoint.bin", "pair_distribution_lab.tsv",
               "pair_distribution_principal.tsv", "contact_angles.tsv", "checkpoint.bin (end state)", "summary.json"]
    page = 4 << 10
    seen = {}   # size -> the file the run failed at ("complete" when it fitted)
    resumed = set()

    def attempt(size):
        if size in seen:
            return seen[size]
        check(mount_tmpfs(mnt, str(size)).returncode == 0, f"mount a tmpfs of {size} bytes")
        try:
            out = os.path.join(mnt, "run")
            r = run(flow, out, strain, *small)
            if r.returncode == 0:
                seen[size] = "complete"
                return "complete"
            found = re.search(r"(?:write to|cannot write|flush of) \S*?/run/([\w.]+?)(?:\.tmp)?[: ]", r.stderr)
            stage = found.group(1) if found else "?"
            if stage == "checkpoint.bin" and last_strain(os.path.join(out, "timeseries.tsv")) >= strain - 1e-9:
                stage += " (end state)"
            seen[size] = stage
            check(r.returncode == 3 and "No space left on device" in r.stderr and found is not None,
                  f"{size >> 10} KiB: exit 3 naming the file and the reason (rc {r.returncode}: {r.stderr.strip()[-200:]!r})")
            have = set(os.listdir(out)) if os.path.isdir(out) else set()
            check("summary.json" not in have or all(o in have for o in outputs),
                  f"{size >> 10} KiB, full at {stage}: no summary.json unless every output exists ({sorted(have)})")
            if stage not in resumed:
                resumed.add(stage)
                subprocess.run(["mount", "-o", "remount,size=256m", mnt], capture_output=True)
                r = run(flow, out, strain, *small, "--resume")
                check(r.returncode == 0, f"full at {stage}: --resume after freeing space completes (rc {r.returncode}) {r.stderr[-200:]}")
                diff = same_outputs(ref, out)
                check(not diff, f"full at {stage}: the resumed outputs are those of an undisturbed run {diff}")
            return stage
        finally:
            subprocess.run(["umount", mnt], capture_output=True)

    def bisect(a, b):
        if attempt(a) == attempt(b) or b - a <= page:
            return
        m = (a + b) // 2 // page * page
        bisect(a, m)
        bisect(m, b)

    try:
        lo, hi = 2 * page, 16 << 20
        check(attempt(hi) == "complete", "the run fits in 16 MiB")
        bisect(lo, hi)
    finally:
        subprocess.run(["umount", mnt], capture_output=True)
    stages = sorted(set(seen.values()) - {"complete"})
    print(f"{len(seen)} sizes tried; a full disk was met at: {stages}")
    for o in outputs:
        check(o in stages, f"a full disk was met writing {o}")


root = tempfile.mkdtemp(prefix=f"suspflow_{WHAT}_")
try:
    status = {"signals": test_signals, "kill9": test_kill9, "refuse": test_refuse, "determinism": test_determinism,
              "determinism_mixed": test_determinism_mixed, "determinism_critical_load": test_determinism_critical_load,
              "determinism_rolling": test_determinism_rolling,
              "lock": test_lock, "diskfull": test_diskfull}[WHAT](root)
finally:
    shutil.rmtree(root, ignore_errors=True)
if status == SKIPPED and not failures:
    sys.exit(SKIPPED)
if failures:
    print(f"{len(failures)} check(s) failed (seed {seed})")
    sys.exit(1)
print("all checks passed")

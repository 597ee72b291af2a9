"""campaign_local: run one run of a campaign (the unit that GNU parallel and Slurm tasks
start), run a whole campaign on this machine with GNU parallel, and report its state.

One run = one process of suspflow-shear/-extension with one thread, in its run folder,
its output appended to ROOT/logs/<id>.log. A lock file keeps two processes (two `run`s,
or a workstation and a cluster on a shared disk) from running the same run at once.
"""
import ctypes
import fcntl
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
import tomllib

from . import campaign_root as cr
from . import commands
FORWARDED = (signal.SIGINT, signal.SIGTERM, signal.SIGUSR1, signal.SIGHUP)
LOCKED = 75  # busy elsewhere: not complete, try again later (EX_TEMPFAIL)


def _die_with_parent():
    # Own session: a Ctrl-C in the terminal reaches the app only through this wrapper. If the
    # wrapper is killed outright the app still gets SIGUSR1, so it checkpoints and exits.
    os.setsid()
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGUSR1)  # PR_SET_PDEATHSIG


def app_command(bin_dir, scene, flow, run_dir, retune=False):
    """retune: the run folder holds a kept run that `restore --ignore` put back under other
    [numerics] (ROOT/logs/<id>.retune); it resumes under the campaign scene's numerics."""
    cmd = [cr.app(bin_dir, flow), scene, "--out", run_dir, "--threads", "1"]
    if "resume" in cr.app_features(bin_dir):
        # complete: no-op; checkpoint: resume; else start over
        return cmd + ["--resume"] + (["--retune"] if retune and "retune" in cr.app_features(bin_dir) else [])
    if os.path.isdir(run_dir) and os.listdir(run_dir):
        return cmd + ["--overwrite"]  # no --resume in this build: start the run again
    return cmd


def run_one(root, rid, bin_dir, slurm=False):
    """Run (or resume) one run; returns its exit status (signals as 128 + n).

    Any of SIGINT, SIGTERM, SIGHUP, SIGUSR1 makes the app checkpoint and exit 75; it reaches
    the app as one SIGUSR1, because the app takes a second SIGINT/SIGTERM as "abort now".
    Under Slurm (slurm=True) SIGTERM is not forwarded: Slurm sends it to the app itself."""
    p = cr.paths(root, rid)
    if not os.path.exists(p["scene"]):
        print(f"suspflow-campaign: {root}: no run {rid} in this campaign", file=sys.stderr)
        return 2
    os.makedirs(os.path.dirname(p["lock"]), exist_ok=True)
    lock = open(p["lock"], "a")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        print(f"suspflow-campaign: {rid} is running elsewhere; not started", file=sys.stderr)
        return LOCKED
    if os.path.exists(os.path.join(p["run_dir"], "summary.json")):
        return 0
    with open(p["scene"], "rb") as f:
        flow = tomllib.load(f)["run"]["flow"]
    cmd = app_command(bin_dir, p["scene"], flow, p["run_dir"], retune=os.path.exists(p["retune"]))
    start = time.time()
    with open(p["log"], "a") as log:
        log.write(f"=== {time.strftime('%Y-%m-%d %H:%M:%S')} on {socket.gethostname()}: {' '.join(cmd)}\n")
        log.flush()
        child = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                 env=dict(os.environ, **cr.APP_ENV), preexec_fn=_die_with_parent)
        received, forwarded = [], []

        def forward(signum, _frame):
            received.append(signum)
            if not forwarded and not (slurm and signum == signal.SIGTERM):
                forwarded.append(signum)
                child.send_signal(signal.SIGUSR1)

        for s in FORWARDED:
            signal.signal(s, forward)
        rc = child.wait()
        rc = 128 - rc if rc < 0 else rc
        seconds = time.time() - start
        log.write(f"=== exit {rc}: {cr.meaning(rc)} after {seconds:.1f} s\n")
    cr.write_status(root, rid, {"exit": rc, "meaning": cr.meaning(rc), "seconds": round(seconds, 2),
                                "host": socket.gethostname(), "end": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                                "signals": [signal.Signals(s).name for s in received]})
    return rc


# ---------------------------------------------------------------- the whole campaign here

def _joblog(path):
    """(sequence number, exit status, runtime, signal) of each finished job of GNU parallel's
    --joblog; the sequence number counts the pending list from 1."""
    try:
        with open(path) as f:
            rows = [l.rstrip("\n").split("\t") for l in f][1:]
    except OSError:
        return []
    return [(int(r[0]), int(r[6]), float(r[3]), int(r[7])) for r in rows if len(r) >= 9]


def _point(row):
    """A manifest row's parameter point: its axis values but the seed."""
    return tuple(sorted((k, v) for k, v in row.items()
                        if k not in ("id", "scene", "run_dir") and not k.endswith(".seed")))


def _version(summary):
    """The build of a summary as a comparable tuple ("suspflow 0.3.0" -> (0, 3, 0); () if none)."""
    words = str(summary.get("version", "")).split()
    try:
        return tuple(int(x) for x in words[-1].split(".")) if words else ()
    except ValueError:
        return ()


def duration_estimates(root, rows, ids):
    """Expected wall seconds of each run in ids (in that order): the mean of the complete runs
    at the same point (other seeds), else of every complete run; None where no run is
    complete. Runs at one point cost alike, while the cost varies tenfold across rates.
    When a campaign changed builds midway, the newest build's runs at a point are taken where
    there are any; the older runs' mean is scaled by the median ratio, newest over older, of
    the points that have both (a faster build is not charged the old runtimes)."""
    by_point = {}
    for r in rows:
        try:
            with open(os.path.join(cr.paths(root, r["id"])["run_dir"], "summary.json")) as f:
                summary = json.load(f)
            seconds = float(summary["wall_seconds"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        by_point.setdefault(_point(r), []).append((_version(summary), seconds))
    mean = lambda xs: sum(xs) / len(xs)
    newest = max((v for runs in by_point.values() for v, _ in runs), default=())
    split = {p: ([s for v, s in runs if v == newest], [s for v, s in runs if v != newest])
             for p, runs in by_point.items()}
    ratios = sorted(mean(new) / mean(old) for new, old in split.values() if new and old and mean(old) > 0)
    scale = ratios[len(ratios) // 2] if ratios else 1.0
    expected = {p: mean(new) if new else scale * mean(old) for p, (new, old) in split.items()}
    overall = mean(list(expected.values())) if expected else None
    point_of = {r["id"]: _point(r) for r in rows}
    return {i: expected.get(point_of[i], overall) for i in ids}


def _duration(s):
    if s is None:
        return "?"
    return f"{s:.0f} s" if s < 120 else (f"{s / 60:.0f} min" if s < 7200 else f"{s / 3600:.1f} h")


class Progress:
    """The campaign's progress line: runs done, failed, running, and the time left."""

    def __init__(self, total, done_before, to_run, jobs, estimate=None):
        """estimate: () -> {id: expected seconds}, over the ids in the order they were queued
        (duration_estimates); without it the mean runtime of this invocation's runs is used."""
        self.total, self.done_before, self.to_run, self.jobs = total, done_before, to_run, jobs
        self.estimate, self.expected, self.expected_at = estimate, None, -1
        self.tty = sys.stderr.isatty()
        self.last, self.last_time = None, 0.0

    def _time_left(self, finished, ok, left):
        if not left:
            return 0
        if self.estimate is not None:
            if self.expected_at != len(finished):   # new summaries: estimate again
                self.expected, self.expected_at = self.estimate(), len(finished)
            done = {seq for seq, *_ in finished}
            times = [t for k, t in enumerate(self.expected.values(), start=1) if k not in done]
            if times and all(t is not None for t in times):
                return sum(times) / self.jobs
        return sum(ok) / len(ok) * math.ceil(left / self.jobs) if ok else None

    def line(self, finished):
        ok = [t for _, rc, t, _ in finished if rc == 0]
        failed = sum(1 for _, rc, _, sig in finished if rc != 0 and not cr.resumable(rc) and not sig)
        stopped = len(finished) - len(ok) - failed
        left = self.to_run - len(finished)
        eta = self._time_left(finished, ok, left)
        text = (f"campaign: {self.done_before + len(ok)}/{self.total} done, {failed} failed, "
                f"{stopped} interrupted, {min(left, self.jobs)} running, {left} to go, "
                f"time left ~{_duration(eta)}")
        return text

    def show(self, finished, final=False):
        text = self.line(finished)
        now = time.time()
        if self.tty:
            print("\r" + text.ljust(100), end="\n" if final else "", file=sys.stderr, flush=True)
        elif final or (text != self.last and now - self.last_time >= 5) or now - self.last_time >= 60:
            print(text, file=sys.stderr, flush=True)
            self.last_time = now
        self.last = text


def run_local(root, bin_dir, jobs, retry_failed):
    rows = cr.read_manifest(root)
    ids, skipped = cr.to_run(root, rows, retry_failed)
    done = sum(1 for r in rows if cr.state(root, r["id"])[0] == "complete")
    print(f"campaign {root}: {len(rows)} runs, {done} complete, {len(ids)} to run on {jobs} cores"
          + (f", {len(skipped)} failed earlier (not retried; --retry-failed)" if skipped else ""), file=sys.stderr)
    joblog = os.path.join(root, "joblog.tsv")
    if ids:
        pending = os.path.join(root, "pending.txt")
        with open(pending, "w") as f:
            f.write("\n".join(ids) + "\n")
        # On Ctrl-C parallel signals the runs; give them time to finish a step and checkpoint.
        cmd = ["parallel", "--will-cite", "--quote", "--jobs", str(jobs), "--joblog", joblog,
               "--termseq", "TERM,300000,KILL,25",
               "--arg-file", pending, *commands.tool("campaign_cli"), "run-one", "--bin", bin_dir, root, "{}"]
        try:
            proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, env=commands.environment())
        except FileNotFoundError:
            raise cr.RootError("GNU parallel is not installed (apt-get install parallel)") from None
        # SIGTERM to us: parallel's SIGINT handling, which sends SIGTERM to the runs (they checkpoint).
        progress = Progress(len(rows), done, len(ids), jobs, estimate=lambda: duration_estimates(root, rows, ids))
        stopped = []
        signal.signal(signal.SIGTERM, lambda *_: (stopped.append(1), proc.send_signal(signal.SIGINT)))
        while True:
            try:
                proc.wait(timeout=2)
                break
            except subprocess.TimeoutExpired:
                progress.show(_joblog(joblog))
            except KeyboardInterrupt:
                stopped.append(1)
                print("\ncampaign: interrupted; waiting for the runs to checkpoint", file=sys.stderr)
        if not stopped:  # parallel does not log the jobs it kills: then only the report below is right
            progress.show(_joblog(joblog), final=True)
    return report(root, rows)


def report(root, rows):
    """Print what is not complete (failures with their logs); 0 when every run is complete."""
    by_state = {}
    for r in rows:
        s, st = cr.state(root, r["id"])
        by_state.setdefault(s, []).append((r["id"], st))
    counts = ", ".join(f"{len(v)} {k}" for k, v in sorted(by_state.items()))
    print(f"campaign {root}: {len(rows)} runs: {counts}")
    for rid, st in by_state.get("failed", []):
        print(f"  failed: {rid}: {cr.meaning(st['exit'])}; log {cr.paths(root, rid)['log']}")
    for rid, st in by_state.get("interrupted", []):
        print(f"  interrupted: {rid}: {cr.meaning(st['exit'])}; log {cr.paths(root, rid)['log']}")
    return 0 if len(by_state.get("complete", [])) == len(rows) else 1

#!/usr/bin/python3
"""threads_speedup.py: one run on one core and on two, side by side, and the speed-up.

For each case the same app, configuration and scene run with --threads 1 and --threads 2 in
turn (1 2 1 2 ...), REPEATS times each; the table gives the median wall seconds, the speed-up
(median over the pairs of t1 / t2), the CPU seconds at 2 threads over those at 1, and whether
the two runs' summaries agree bit for bit (kappa, steps).  Nothing else should run.

  bench/threads_speedup.py [--bin build/apps] [--repeats 3] [--work DIR]

Cases: N = 500 and N = 2000 (suspflow-init, seed 1; 5:5:2 and 5:5:1), simple shear and planar extension,
rate 0.02 from the contact-free start (below thickening).  A thickened state needs a strain of
order one first (hours at N = 2000), so it is not among them.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

CASES = [  # (N, flow, rate, strain)
    (500, "shear", 0.02, 0.3),
    (500, "extension", 0.02, 0.3),
    (2000, "shear", 0.02, 0.05),
    (2000, "extension", 0.02, 0.05),
]


def timed(cmd):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="build/apps")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--work", default=None, help="folder for configurations and runs (default: a temporary one)")
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="threads_speedup.")
    os.makedirs(work, exist_ok=True)
    env_note = "OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=1"
    os.environ.update(OPENBLAS_NUM_THREADS="1", OMP_THREAD_LIMIT="1")
    print(f"# {args.bin}, {args.repeats} runs per thread count, {env_note}")
    print("| N | flow | rate | strain | wall s, 1 thread | wall s, 2 threads | speed-up | CPU 2 / CPU 1 | same result |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n, flow, rate, strain in CASES:
        conf = os.path.join(work, f"conf{n}.txt")
        if not os.path.exists(conf):
            subprocess.run([os.path.join(args.bin, "suspflow-init"), "--n", str(n), "--seed", "1", "--out", conf, "--threads", "1"],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        walls = {1: [], 2: []}
        cpus = {1: [], 2: []}
        summaries = {}
        for _ in range(args.repeats):
            for threads in (1, 2):
                out = os.path.join(work, f"run_{n}_{flow}_{rate}_{threads}")
                cmd = [os.path.join(args.bin, f"suspflow-{flow}"), "--config", conf, "--rate", str(rate), "--strain", str(strain),
                       "--threads", str(threads), "--out", out, "--overwrite"]
                wall, cpu = timed(cmd)
                walls[threads].append(wall)
                cpus[threads].append(cpu)
                with open(os.path.join(out, "summary.json")) as f:
                    s = json.load(f)
                summaries[threads] = (s["kappa"], s["steps"])
        ratios = [a / b for a, b in zip(walls[1], walls[2])]
        same = "yes" if summaries[1] == summaries[2] else f"NO {summaries[1]} vs {summaries[2]}"
        print(f"| {n} | {flow} | {rate} | {strain} | {statistics.median(walls[1]):.2f} | {statistics.median(walls[2]):.2f} | "
              f"{statistics.median(ratios):.2f}x | {statistics.median(cpus[2]) / statistics.median(cpus[1]):.2f} | {same} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()

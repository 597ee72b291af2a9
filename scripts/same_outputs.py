#!/usr/bin/python3
"""same_outputs.py: prove that a change of the code leaves the simulations as they were.

    scripts/same_outputs.py run BIN OUT      run the fixed cases with the apps in BIN into OUT/<case>/
    scripts/same_outputs.py compare A B      compare two such folders; exit 0 when all are the same

The cases cover each flow, one and two sizes, a thickened state (implicit springs, the
stiffness feedback), a critical-load cohesive contact law, rolling and twisting resistance,
stress control, a sequence of stages and a run resumed from a checkpoint written by an
interrupt. compare asks for the same bytes in every output file (pair distributions compared
decompressed) and the same summary.json less its wall time.
A refactoring must pass it unchanged; where a reordering of sums is unavoidable, say so and
compare the time series with a tolerance instead (--tolerance).
"""
import argparse
import gzip
import json
import os
import signal
import subprocess
import sys
import time

SMALL = ["--set", "particles.generator.n=150", "--set", "output.snapshot_interval=0.1"]
CASES = {
    "shear_mono": ("suspflow-shear", ["--rate", "0.05", "--strain", "0.3",
                   "--set", "output.checkpoint_interval=0.05"] + SMALL),
    "extension_bidisperse": ("suspflow-extension", ["--rate", "0.02", "--strain", "0.3",
                             "--set", "particles.generator.size_ratio=1.4"] + SMALL),
    "mixed_beta3_0.5": ("suspflow-mixed", ["--beta3", "0.5", "--rate", "0.02", "--strain", "0.3"] + SMALL),
    "shear_thickened": ("suspflow-shear", ["--rate", "0.2", "--strain", "0.3",
                        "--set", "particles.generator.phi=0.56"] + SMALL),
    "extension_stress": ("suspflow-extension", ["--stress", "0.1", "--strain", "0.3"] + SMALL),
    "shear_critical_load_cohesive": ("suspflow-shear", ["--rate", "0.2", "--strain", "0.3",
                                     "--set", "particles.generator.phi=0.56",
                                     "--set", "physics.friction=critical-load",
                                     "--set", "physics.critical_load=0.05",
                                     "--set", "physics.cohesion=0.02"] + SMALL),
    "shear_rolling": ("suspflow-shear", ["--rate", "0.05", "--strain", "0.3",
                      "--set", "particles.generator.phi=0.56",
                      "--set", "physics.mu_rolling=0.1",
                      "--set", "physics.mu_twisting=0.05"] + SMALL),
}
SEQUENCE = """[run]
flow = "shear"
[[run.stage]]
rate = 0.05
strain = 0.1
[[run.stage]]
stress = 0.1
strain = 0.1
"""
RESUMED = "shear_mono_resumed"   # shear_mono stopped by SIGINT and resumed: must equal shear_mono


def run_case(bin_dir, out, name, app, args, quiet):
    folder = os.path.join(out, name)
    cmd = [os.path.join(bin_dir, app)] + args + ["--out", folder, "--overwrite"]
    subprocess.run(cmd, check=True, stdout=quiet, stderr=quiet)


def run_resumed(bin_dir, out, quiet):
    app, args = CASES["shear_mono"]
    folder = os.path.join(out, RESUMED)
    base = [os.path.join(bin_dir, app)] + args + ["--out", folder]
    first = subprocess.Popen(base + ["--overwrite"], stdout=quiet, stderr=quiet)
    deadline = time.time() + 600
    while not os.path.exists(os.path.join(folder, "checkpoint.bin")) and first.poll() is None:
        if time.time() > deadline:
            first.kill()
            sys.exit(f"{RESUMED}: no checkpoint within 600 s")
        time.sleep(0.05)
    if first.poll() is None:
        first.send_signal(signal.SIGINT)
    first.wait()
    if os.path.exists(os.path.join(folder, "summary.json")):
        sys.exit(f"{RESUMED}: the run ended before it could be interrupted")
    subprocess.run(base + ["--resume"], check=True, stdout=quiet, stderr=quiet)


def cmd_run(a):
    os.makedirs(a.out, exist_ok=True)
    quiet = subprocess.DEVNULL
    for name, (app, args) in CASES.items():
        run_case(a.bin, a.out, name, app, args, quiet)
        print(f"ran {name}")
    scene = os.path.join(a.out, "sequence.toml")
    with open(scene, "w") as f:
        f.write(SEQUENCE)
    run_case(a.bin, a.out, "shear_sequence", "suspflow-shear", [scene] + SMALL, quiet)
    print("ran shear_sequence")
    run_resumed(a.bin, a.out, quiet)
    print(f"ran {RESUMED}")
    return 0


def read(path):
    with open(path, "rb") as f:
        data = f.read()
    return gzip.decompress(data) if path.endswith(".gz") else data


def scene_less_folder(data, drop):
    """scene.toml less the lines that name the run folder and the scene file (and `drop`)."""
    keys = ("dir = ", "# Resolved scene (from ") + drop
    return [line for line in data.decode().splitlines() if not line.startswith(keys)]


def summary_less_wall(path):
    with open(path) as f:
        s = json.load(f)
    s.pop("wall_seconds", None)
    return s


def rows_close(a, b, tol):
    ra, rb = a.decode().splitlines(), b.decode().splitlines()
    if len(ra) != len(rb) or ra[:1] != rb[:1]:
        return False
    for la, lb in zip(ra[1:], rb[1:]):
        fa, fb = la.split("\t"), lb.split("\t")
        if len(fa) != len(fb):
            return False
        for x, y in zip(fa, fb):
            if x != y and abs(float(x) - float(y)) > tol * max(1.0, abs(float(x))):
                return False
    return True


def compare_case(a, b, tol, drop=()):
    """The differences of one case folder pair, as lines; `drop`: scene.toml keys left out."""
    skip = {"checkpoint.bin", "checkpoint.bin.previous", "run.lock", "sequence.toml"}
    names_a = sorted(n for n in os.listdir(a) if n not in skip)
    names_b = sorted(n for n in os.listdir(b) if n not in skip)
    if names_a != names_b:
        return [f"files differ: {sorted(set(names_a) ^ set(names_b))}"]
    out = []
    for n in names_a:
        pa, pb = os.path.join(a, n), os.path.join(b, n)
        if n == "summary.json":
            if summary_less_wall(pa) != summary_less_wall(pb):
                out.append("summary.json differs (wall time aside)")
            continue
        da, db = read(pa), read(pb)
        if da == db or (n == "scene.toml" and scene_less_folder(da, drop) == scene_less_folder(db, drop)):
            continue
        if tol and n == "timeseries.tsv" and rows_close(da, db, tol):
            out.append(f"timeseries.tsv within {tol}, not bitwise")
            continue
        out.append(f"{n} differs")
    return out


def cmd_compare(a):
    cases = list(CASES) + ["shear_sequence", RESUMED]
    bad = 0
    for name in cases:
        pa, pb = os.path.join(a.a, name), os.path.join(a.b, name)
        if not (os.path.isdir(pa) and os.path.isdir(pb)):
            print(f"{name}: missing in {a.a if not os.path.isdir(pa) else a.b}")
            bad += 1
            continue
        diffs = compare_case(pa, pb, a.tolerance)
        print(f"{name}: " + ("same" if not diffs else "; ".join(diffs)))
        bad += any("within" not in d for d in diffs)
    # The resumed run against the uninterrupted one, within one build.
    for root in dict.fromkeys((a.a, a.b)):
        diffs = compare_case(os.path.join(root, "shear_mono"), os.path.join(root, RESUMED), 0, ("overwrite = ",))
        print(f"{root}: resumed against uninterrupted: " + ("same" if not diffs else "; ".join(diffs)))
        bad += bool(diffs)
    return 0 if bad == 0 else 1


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("bin", help="folder of the apps (build/apps)")
    r.add_argument("out")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--tolerance", type=float, default=0.0,
                   help="accept time series that agree to this relative tolerance (not bitwise)")
    a = p.parse_args()
    return cmd_run(a) if a.cmd == "run" else cmd_compare(a)


if __name__ == "__main__":
    sys.exit(main())

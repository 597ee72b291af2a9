#!/usr/bin/python3
"""refresh_results.py: rewrite the generated tables of a results page from a run archive.

    /usr/bin/python3 scripts/refresh_results.py [--check] PAGE.md [RUN_DIR_OR_ROOT...]

Between the markers

    <!-- generated: NAME -->
    ...
    <!-- end generated -->

it puts the current output of NAME: `count` (runs per seed), `flows` (suspflow-analyze
--flows), `claims` (suspflow-analyze --claims, headings one level down), `beta3`
(suspflow-analyze --beta3), or `against` (shear beside extension with the same point of a
second archive). A block reads the archives given on
the command line, or those it names after NAME, relative to the page's folder:

    <!-- generated: against ../campaigns/results/STUDY ../campaigns/results/REFERENCE -->

(`against` always names its two.) `claims` also takes `network_z=Z`, the contacts per particle
from which a point counts as above thickening (suspflow-analyze --claims --network-z Z):

    <!-- generated: claims network_z=1 ../campaigns/results/STUDY -->

The prose around the blocks is left alone: it must be reread
when the numbers move. --check changes nothing and exits 1 when the page differs from what the
archives give (a test keeps docs/results.md in step with its archives). Bad input: one line, exit 2.
"""
import argparse
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import suspflow_analysis as sa  # noqa: E402
import suspflow_claims  # noqa: E402

BLOCK = re.compile(r"(<!-- generated: (\w+)((?: [^ \n]+)*?) -->\n)(.*?)(<!-- end generated -->)", re.S)


def count_text(points):
    seeds = {}
    for p in points:
        for r in p.runs:
            seeds[r.seed] = seeds.get(r.seed, 0) + 1
    total = sum(seeds.values())
    per_seed = ", ".join(f"seed {s}: {n}" for s, n in sorted(seeds.items(), key=lambda kv: (kv[0] is None, kv[0])))
    return f"{total} runs archived ({per_seed})."


def claims_text(points, network_z=suspflow_claims.NETWORK_Z):
    return suspflow_claims.report(points, network_z).replace("\n### ", "\n#### ")


def positive(name, text):
    try:
        x = float(text)
    except ValueError:
        x = float("nan")
    if not 0 < x < float("inf"):
        raise ValueError(f"{name}={text} is out of range; expected 0 < {name} < inf")
    return x


# name: (the table or text of one archive's points, or of a study's and a reference's;
# how many archive sets it reads; its options, name=value in the marker, each with its parser)
GENERATORS = {
    "count": (count_text, 1, {}),
    "flows": (sa.flow_comparison_table, 1, {}),
    "claims": (claims_text, 1, {"network_z": positive}),
    "against": (sa.flow_comparison_against, 2, {}),
    "beta3": (sa.flow_type_table, 1, {}),
}


def refresh(text, default_paths, page_dir="."):
    """The page with every generated block rewritten; ValueError names an unknown or
    ill-formed block."""
    loaded = {}

    def points(paths):
        key = tuple(paths)
        if key not in loaded:
            loaded[key] = sa.load_points(list(paths))
        return loaded[key]

    def replace(m):
        name, named = m.group(2), m.group(3).split()
        if name not in GENERATORS:
            raise ValueError(f"unknown generated block '{name}' (known: {', '.join(GENERATORS)})")
        generate, sets, known = GENERATORS[name]
        options = {}
        for key, value in (x.split("=", 1) for x in named if "=" in x):
            if key not in known:
                raise ValueError(f"generated block '{name}' has no option '{key}' "
                                 f"(known: {', '.join(known) or 'none'})")
            options[key] = known[key](key, value)
        paths = [os.path.join(page_dir, x) for x in named if "=" not in x]
        if sets == 2:
            if len(paths) != 2:
                raise ValueError(f"generated block '{name}' names {len(paths)} archives; it takes two "
                                 "(the study's and the reference's)")
            out = generate(points(paths[:1]), points(paths[1:]))
        else:
            if not paths and not default_paths:
                raise ValueError(f"generated block '{name}' names no archive, and none is given")
            out = generate(points(paths or default_paths), **options)
        return m.group(1) + out.strip("\n") + "\n" + m.group(5)
    return BLOCK.sub(replace, text)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="refresh_results.py", description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="change nothing; exit 1 if the page is out of date")
    ap.add_argument("page", metavar="PAGE.md")
    ap.add_argument("paths", nargs="*", metavar="RUN_DIR_OR_ROOT")
    a = ap.parse_args(argv)
    try:
        with open(a.page) as f:
            text = f.read()
        if not BLOCK.search(text):
            raise ValueError("no <!-- generated: NAME --> ... <!-- end generated --> block")
        new = refresh(text, a.paths, os.path.dirname(os.path.abspath(a.page)))
    except (OSError, ValueError, sa.AnalysisError) as e:
        print(f"refresh_results.py: {a.page}: {e}", file=sys.stderr)
        return 2
    if a.check:
        if new != text:
            print(f"refresh_results.py: {a.page} is out of date with its archives; run "
                  f"/usr/bin/python3 scripts/refresh_results.py {a.page} {' '.join(a.paths)} and reread its prose",
                  file=sys.stderr)
            return 1
        return 0
    if new != text:
        tmp = a.page + ".tmp"
        with open(tmp, "w") as f:
            f.write(new)
        os.replace(tmp, a.page)
        print(f"refreshed {a.page}")
    else:
        print(f"{a.page}: up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())

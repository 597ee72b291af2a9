#!/usr/bin/python3
"""suspflow-analyze: ensemble table over seeds of suspflow run folders.

    suspflow-analyze [--out table.tsv] [--json table.json] [--flows | --claims [--network-z Z] | --beta3] RUN_DIR_OR_ROOT...

Groups runs by (flow, phi, size_ratio, rate, n); per response function: mean of the per-run
means, std over runs (ddof 1), sem = std/sqrt(M). Failed = folders with scene.toml and no
summary.json. Prints a markdown table of kappa (with --flows: shear beside extension at each
phi, a2/a1 and rate, with their ratio, whose error takes each point's sem but not below the
runs' mean block sem / sqrt(M), Z, angles and extension's pressure ratios; with
--claims: the figures behind each claim of the paper's section 3, scripts/suspflow_claims.py,
with a point above thickening where Z >= --network-z contacts per particle in both flows;
with --beta3: kappa, lambda0, lambda3, angle, p, Z and sliding against the flow type);
bad input: one line naming the file, exit 2.
"""
import argparse
import json
import os
import sys

from . import analysis as sa  # noqa: E402
from . import claims as suspflow_claims  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(prog="suspflow-analyze", description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the table as TSV")
    ap.add_argument("--json", help="write the table as JSON")
    shown = ap.add_mutually_exclusive_group()
    shown.add_argument("--flows", action="store_true", help="print shear beside extension per point")
    shown.add_argument("--claims", action="store_true", help="print the figures behind each claim of the paper")
    shown.add_argument("--beta3", action="store_true",
                       help="print the response functions against the flow type beta3 (extension 0 ... shear 1)")
    ap.add_argument("--network-z", type=float, default=suspflow_claims.NETWORK_Z, metavar="Z",
                    help="with --claims: contacts per particle from which a point is above thickening "
                         f"(default {suspflow_claims.NETWORK_Z:g}; Z > 0)")
    ap.add_argument("paths", nargs="+", metavar="RUN_DIR_OR_ROOT")
    args = ap.parse_args(argv)
    if not args.network_z > 0 or args.network_z == float("inf"):
        print(f"suspflow-analyze: --network-z {args.network_z:g} is out of range; expected 0 < Z < inf", file=sys.stderr)
        return 2
    if args.network_z != suspflow_claims.NETWORK_Z and not args.claims:
        print("suspflow-analyze: --network-z is for --claims", file=sys.stderr)
        return 2
    try:
        points = sa.load_points(args.paths)
        if args.out:
            sa.write_tsv(points, args.out)
        if args.json:
            with open(args.json, "w") as f:
                json.dump(sa.to_json(points), f, indent=1)
    except sa.AnalysisError as e:
        print(f"suspflow-analyze: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"suspflow-analyze: cannot write {e.filename}: {e.strerror}", file=sys.stderr)
        return 2
    for note in sa.ensemble_warnings(points):
        print(f"suspflow-analyze: warning: {note}", file=sys.stderr)
    try:
        text = (suspflow_claims.report(points, args.network_z) if args.claims
                else sa.flow_comparison_table(points) if args.flows
                else sa.flow_type_table(points) if args.beta3 else sa.markdown_table(points))
    except sa.AnalysisError as e:   # --claims reads the contact-angle tables
        print(f"suspflow-analyze: {e}", file=sys.stderr)
        return 2
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

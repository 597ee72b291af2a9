#!/usr/bin/python3
"""suspflow-export: a run folder's snapshots for other tools.

    suspflow-export --gsd RUN_DIR [--out FILE]

--gsd writes RUN_DIR/snapshots.gsd (HOOMD-blue's format; gsd.hoomd and MDAnalysis read it) from
RUN_DIR/snapshots.xyz: one frame per snapshot, the deformed cell as the box, radii as diameters,
the strain in each frame's log. snapshots.xyz itself reads in ASE (ase.io.read(path, ":")).
Bad input: one line naming the file, exit 2.
"""
import argparse
import os
import sys

from . import export as se  # noqa: E402


def main():
    p = argparse.ArgumentParser(prog="suspflow-export", description=__doc__.split("\n")[1])
    p.add_argument("--gsd", action="store_true", help="write snapshots.gsd (HOOMD-blue GSD)")
    p.add_argument("--out", help="output file (default RUN_DIR/snapshots.gsd)")
    p.add_argument("run_dir", metavar="RUN_DIR")
    args = p.parse_args()
    if not args.gsd:
        p.error("choose a format: --gsd")
    try:
        path, n = se.export_gsd(args.run_dir, args.out)
    except se.ExportError as e:
        print(f"suspflow-export: {e}", file=sys.stderr)
        return 2
    except ImportError:
        print("suspflow-export: --gsd needs Debian's python3-gsd (apt-get install python3-gsd)", file=sys.stderr)
        return 2
    print(f"suspflow-export: {n} frames -> {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

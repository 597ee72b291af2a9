#!/usr/bin/python3
"""suspflow-campaign: parameter sweeps of suspflow runs, on this machine or on Slurm.

    suspflow-campaign expand CAMPAIGN.toml [--root ROOT] [--bin DIR] [--force]
    suspflow-campaign run ROOT [--jobs N] [--retry-failed]
    suspflow-campaign slurm ROOT [--runs-per-task K] [--time T] [--warn S] [--partition P] [--submit]
    suspflow-campaign status ROOT
    suspflow-campaign aggregate ROOT [--out DIR]
    suspflow-campaign archive ROOT DEST       (keep finished runs' results, e.g. in the repository)
    suspflow-campaign keep ROOT DEST          (copy stopped runs, checkpoint included, to carry them on)
    suspflow-campaign restore ROOT SRC        (put archived results and kept runs back into an expanded ROOT)
    suspflow-campaign run-one ROOT ID          (what `run` and the Slurm tasks start)

expand writes ROOT/manifest.tsv, ROOT/scenes/<id>.toml and ROOT/runs/<id>/ after every
scene has passed the app's validation (nothing is written otherwise). run and slurm start
only what is not complete; a run that was interrupted resumes from its checkpoint; runs
that failed are listed with their logs and retried only with --retry-failed. Exit status:
0 success (run/status: every run complete), 1 runs not complete, 2 bad input.
See docs/campaigns.md.
"""
import argparse
import os
import sys

from . import campaign_aggregate  # noqa: E402
from . import campaign_archive  # noqa: E402
from . import campaign_keep  # noqa: E402
from . import campaign_local  # noqa: E402
from . import campaign_root as cr  # noqa: E402
from . import campaign_slurm  # noqa: E402
from . import campaign_spec  # noqa: E402


def cores():
    return len(os.sched_getaffinity(0))


def cmd_expand(a):
    campaign = campaign_spec.load_campaign(a.campaign, a.root)
    bin_dir = cr.find_bin(a.bin)
    cr.expand(campaign, bin_dir, force=a.force)
    print(f"campaign {campaign.name}: {len(campaign.runs)} runs -> {os.path.join(campaign.root, 'manifest.tsv')}")
    return 0


def root_bin(a):
    return cr.find_bin(a.bin or cr.read_meta(a.root)["bin"])


def cmd_run(a):
    return campaign_local.run_local(a.root, root_bin(a), a.jobs or cores(), a.retry_failed)


def cmd_run_one(a):
    return campaign_local.run_one(a.root, a.id, root_bin(a), a.slurm)


def cmd_status(a):
    cr.read_meta(a.root)
    return campaign_local.report(a.root, cr.read_manifest(a.root))


def cmd_slurm(a):
    path, n, per_task = campaign_slurm.write_array(
        a.root, root_bin(a), a.runs_per_task, a.time, a.warn, a.partition, a.account, a.mem_per_cpu,
        a.max_array, a.throttle, a.retry_failed, a.force)
    if path is None:
        print(f"campaign {a.root}: nothing left to run")
        return 0
    print(f"{path}: {n} runs, {per_task} per array task")
    if a.submit:
        print(f"submitted job {campaign_slurm.submit(a.root, path)}")
    return 0


def cmd_aggregate(a):
    campaign_aggregate.aggregate(a.root, a.out)
    return 0


def cmd_archive(a):
    copied, kept = campaign_archive.archive(a.root, a.dest)
    print(f"campaign {a.root}: {copied} finished runs archived in {a.dest}, {kept} already there")
    return 0


def cmd_restore(a):
    restored, resumable, retuned, done, unknown = campaign_archive.restore(a.root, a.src, a.ignore)
    print(f"campaign {a.root}: {restored} runs restored from {a.src}, {resumable} stopped runs put back to resume"
          + (f" ({retuned} of them under this campaign's numerics, with --retune)" if retuned else "") + ", "
          f"{done} already complete or further along"
          + (f"; {len(unknown)} runs of {a.src} are not in this campaign (first: {unknown[0]})" if unknown else ""))
    return 0


def cmd_keep(a):
    kept, unchanged, removed = campaign_keep.keep(a.root, a.dest)
    print(f"campaign {a.root}: {kept} stopped runs kept in {a.dest}, {unchanged} kept already as far, "
          f"{removed} removed there as complete here")
    return 0


def parser():
    ap = argparse.ArgumentParser(prog="suspflow-campaign", description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)

    def add(name, func, help_text, root=True):
        p = sub.add_parser(name, help=help_text)
        if root:
            p.add_argument("root", metavar="ROOT", help="the campaign folder (campaign.root)")
            p.add_argument("--bin", help="folder of suspflow-shear/-extension (default: the one used by expand)")
        p.set_defaults(func=func)
        return p

    p = add("expand", cmd_expand, "expand a campaign file into scenes, run folders and a manifest", root=False)
    p.add_argument("campaign", metavar="CAMPAIGN.toml")
    p.add_argument("--root", help="output folder (default: campaign.root of the file)")
    p.add_argument("--bin", help="folder of suspflow-shear/-extension (default: build/apps of this repository)")
    p.add_argument("--force", action="store_true", help="rewrite scenes of runs that already have outputs")

    p = add("run", cmd_run, "run what is left with GNU parallel, one thread per run")
    p.add_argument("--jobs", type=int, help="runs at once (default: the cores available)")
    p.add_argument("--retry-failed", action="store_true", help="also rerun runs whose last attempt failed")

    p = add("run-one", cmd_run_one, "run or resume one run of the campaign")
    p.add_argument("id", metavar="ID")
    p.add_argument("--slurm", action="store_true", help="in a Slurm task: leave SIGTERM to Slurm")

    p = add("slurm", cmd_slurm, "write (and submit) a job array for what is left")
    p.add_argument("--runs-per-task", type=int, default=4, help="runs packed into each array task (CPUs per task)")
    p.add_argument("--time", default="24:00:00", help="time limit of an array task (sbatch --time)")
    p.add_argument("--warn", type=int, default=300,
                   help="seconds before the limit at which the runs are told to checkpoint and stop")
    p.add_argument("--partition")
    p.add_argument("--account")
    p.add_argument("--mem-per-cpu", help="e.g. 2G")
    p.add_argument("--max-array", type=int, default=1000, help="the cluster's array-size cap (MaxArraySize - 1)")
    p.add_argument("--throttle", type=int, help="at most this many array tasks at once (%%N)")
    p.add_argument("--retry-failed", action="store_true")
    p.add_argument("--force", action="store_true", help="write even while earlier array jobs are queued")
    p.add_argument("--submit", action="store_true", help="sbatch the array")

    add("status", cmd_status, "count runs by state; list failures with their logs")

    p = add("aggregate", cmd_aggregate, "ensemble table and figures (suspflow-analyze, figures.py)")
    p.add_argument("--out", help="output folder (default: ROOT/aggregate)")

    p = add("archive", cmd_archive, "copy the results of finished runs (no checkpoints, no logs) to DEST/<id>/")
    p.add_argument("dest", metavar="DEST")
    p = add("keep", cmd_keep, "copy stopped runs (checkpointed, not complete, not running) to DEST/<id>/")
    p.add_argument("dest", metavar="DEST")
    p = add("restore", cmd_restore, "put archived results and kept runs into the run folders of ROOT (same scenes only)")
    p.add_argument("src", metavar="SRC")
    p.add_argument("--ignore", action="append", default=[], metavar="KEY",
                   help="a dotted scene key left out of the comparison (repeatable), e.g. numerics.skin")
    return ap


def main(argv=None):
    a = parser().parse_args(argv)
    if getattr(a, "jobs", None) is not None and a.jobs < 1 or getattr(a, "runs_per_task", 1) < 1:
        print("suspflow-campaign: --jobs and --runs-per-task must be >= 1", file=sys.stderr)
        return 2
    try:
        return a.func(a)
    except (campaign_spec.CampaignError, cr.RootError) as e:
        print(f"suspflow-campaign: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

"""commands.py: how the package's tools start one another as processes (GNU parallel's runs,
Slurm tasks, a campaign's aggregation): this interpreter running the tool's module, with the
package importable in the child whether it is installed or read from a source tree."""
import os
import shlex
import sys

PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
# The source tree's root when the package is read from it (python/suspflow): its build/apps.
SOURCE_TREE = os.path.dirname(PACKAGE_PARENT)


def tool(module):
    """The command line of the tool in suspflow.<module> (campaign_cli, analyze_cli, figures)."""
    return [sys.executable, "-m", f"suspflow.{module}"]


def tool_text(module):
    """The same as one shell word sequence, with the package path set (for job scripts)."""
    return f"PYTHONPATH={shlex.quote(PACKAGE_PARENT)}${{PYTHONPATH:+:$PYTHONPATH}} " + \
        " ".join(shlex.quote(w) for w in tool(module))


def environment():
    """os.environ with the package importable."""
    env = dict(os.environ)
    env["PYTHONPATH"] = PACKAGE_PARENT + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env

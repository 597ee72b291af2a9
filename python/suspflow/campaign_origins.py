"""campaign_origins: which line of which file a resolved scene's key came from, so an error the
app reports against a run's --set key or a generated scene (ROOT/scenes/<id>.toml:LINE) is told
against the campaign file or the base scene the user wrote.

tomllib gives no line numbers, so the files are scanned line by line: table headers and
`key = value` lines at the start of a line (the form of every scene and campaign file), dotted
and quoted-free keys alike. A key set by a multi-line value or an inline table inside a value
is found at the line its key stands on.
"""
import os
import re

from . import campaign_spec as spec

_HEADER = re.compile(r"^\s*\[\[?\s*([A-Za-z0-9_.\-]+)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_][A-Za-z0-9_.\-]*)\s*=")
_MESSAGE = re.compile(r"(?P<file>[^\s:]+\.toml):(?P<line>\d+): ")


def key_lines(text):
    """[(dotted key with its table prefix, line number)] in file order."""
    out, table = [], ""
    for number, line in enumerate(text.splitlines(), start=1):
        header = _HEADER.match(line)
        if header:
            table = header.group(1)
            continue
        key = _KEY.match(line)
        if key:
            out.append((f"{table}.{key.group(1)}" if table else key.group(1), number))
    return out


def key_at(text, number):
    """The dotted key set on line `number` of a scene text, or None."""
    for dotted, n in key_lines(text):
        if n == number:
            return dotted
    return None


def _read(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


def origin(campaign, key):
    """'FILE:LINE' of the campaign line (or else the base scene's) that sets scene key `key`."""
    names = {key} | {short for short, full in spec.SHORT_KEYS.items() if full == key}
    wanted = {f"scene.{key}", "group.scene." + key}
    wanted |= {f"{table}.{n}" for table in ("axes", "group") for n in names}
    text = _read(campaign.path)
    for dotted, n in key_lines(text):
        if dotted in wanted:
            return f"{os.path.relpath(campaign.path)}:{n}"
    base = _base_path(campaign, text)
    if base:
        for dotted, n in key_lines(_read(base)):
            if dotted == key:
                return f"{os.path.relpath(base)}:{n}"
    return None


def _base_path(campaign, text):
    for dotted, n in key_lines(text):
        if dotted == "campaign.base":
            line = text.splitlines()[n - 1]
            value = line.split("=", 1)[1].split("#", 1)[0].strip().strip("\"'")
            return os.path.join(os.path.dirname(campaign.path), value)
    return None


def retold(campaign, scene_text, message):
    """The app's message about a generated scene, with its FILE:LINE replaced by the line of
    the campaign (or base scene) that set the key; unchanged when no such line is found."""
    m = _MESSAGE.search(message)
    if not m:
        return message
    key = key_at(scene_text, int(m.group("line")))
    where = origin(campaign, key) if key else None
    if not where:
        return message
    return message[:m.start()] + where + ": " + message[m.end():]


def retold_override(campaign, sets, message):
    """The app's message about one of a run's --set arguments ("--set key=value: ..."), with the
    argument replaced by the line of the campaign file that set the key; unchanged otherwise."""
    for assignment in sets:
        prefix = f"--set {assignment}: "
        at = message.find(prefix)
        if at < 0:
            continue
        where = origin(campaign, assignment.split("=", 1)[0].strip())
        if where:
            return message[:at] + where + ": " + message[at + len(prefix):]
    return message

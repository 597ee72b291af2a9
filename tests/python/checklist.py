"""checklist: the ok/FAIL lines of the script tests and the failures they collect."""
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)

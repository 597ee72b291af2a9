#!/usr/bin/python3
"""test_declared_access.py: every World field a system's source touches is in its declared access.

The pipeline proves from the declarations (engine/runtime/access.hpp) that systems running side by
side never race; that proof is only as good as the declarations. This check reads each system's
source (its .cpp, its header and the systems/shared/ files they include), collects every
`world.<member>[.<field>]` it touches, directly or through a reference bound to one
(`auto& pairs = world.pairs;`), maps each to its runtime::Field, and fails on any that the
file's access() lists leave out, and on any member it cannot map (extend FIELDS with it).
A file holding several systems is checked against the union of their declarations.

    /usr/bin/python3 tests/python/test_declared_access.py [SOURCE_ROOT]
"""
import os
import re
import sys

# (World member, its field or None for any) -> runtime::Field (or a tuple of them); None: needs
# no declaration.
FIELDS = {
    ("particles", "position"): "position", ("particles", "radius"): "radius",
    ("particles", "species"): "radius", ("particles", "velocity_na"): "velocity",
    ("particles", "omega_na"): "velocity", ("particles", "size"): None,
    ("pairs", "i"): "pair_list", ("pairs", "j"): "pair_list",
    ("pairs", "size"): "pair_list",
    ("pairs", "r"): "pair_geometry", ("pairs", "normal"): "pair_geometry", ("pairs", "shift"): "pair_geometry",
    ("pairs", "tracked"): "pair_geometry",   # the image and tracking of the minimum image (pair_update)
    ("pairs", "distance"): "pair_geometry", ("pairs", "gap"): "pair_geometry",
    ("pairs", "contact"): "pair_state", ("pairs", "sliding"): "pair_state", ("pairs", "xi"): "pair_state",
    ("pairs", "max_slip_speed"): "pair_state",
    ("pairs", "resize"): "pair_list", ("particle_pairs", None): "pair_list",
    # A member passed whole (to a helper) needs every field it holds.
    ("pairs", None): ("pair_list", "pair_geometry", "pair_state"),
    ("particles", None): ("position", "radius", "velocity"),
    ("interactions", None): ("resistance", "contact_load", "repulsion_load"),
    ("interactions", "block_ii"): "resistance", ("interactions", "block_ij"): "resistance",
    ("interactions", "block_jj"): "resistance", ("interactions", "zeta"): "resistance",
    ("interactions", "ell"): "resistance", ("interactions", "load_strain"): "resistance",
    ("interactions", "load_contact"): "contact_load", ("interactions", "spring_force_i"): "contact_load",
    ("interactions", "spring_normal"): "contact_load", ("interactions", "stiffness_normal"): "contact_load",
    ("interactions", "stiffness_tangential"): "contact_load", ("interactions", "stiffness_load"): "contact_load",
    ("interactions", "resize_contact"): "contact_load", ("interactions", "resize_stiffness"): "contact_load",
    ("interactions", "has_stiffness"): "contact_load", ("interactions", "stiffness_direction"): "contact_load",
    ("interactions", "has_direction"): "contact_load", ("interactions", "resize_resistance"): "resistance",
    ("interactions", "repulsion"): "repulsion_load", ("interactions", "resize_repulsion"): "repulsion_load",
    ("cell", None): "cell", ("flow", None): "flow", ("clock", None): "clock",
    ("linear", None): "linear_system", ("stress", None): "stress", ("corrector_stress", None): "stress",
    ("integrator", None): "integrator_state", ("neighbours", None): "neighbour_state",
    ("control", None): "rate", ("stress_request", None): "stress_request",
    ("contact_trial", None): "contact_trial", ("brownian", None): "brownian",
    ("rolling", None): "rolling_state", ("rolling", "torque"): "rolling_load",
    ("rolling", "stiffness_rolling"): "rolling_load", ("rolling", "stiffness_twisting"): "rolling_load",
    ("rolling", "stiffness_torque"): "rolling_load", ("rolling", "enabled"): None,
}
# Not pipeline nodes: the run loop calls Observe outside the step; schedule builds the graph.
SKIP = {"schedule.cpp", "microstructure.cpp"}


def field_of(member, sub):
    for key in ((member, sub), (member, None)):
        if key in FIELDS:
            return FIELDS[key], True
    return None, False


def sources_of(root, cpp):
    """The .cpp, its header and the systems/shared/ files either includes."""
    stem = cpp[:-4]
    files = [os.path.join(root, "systems", cpp)]
    header = os.path.join(root, "systems", stem + ".hpp")
    if os.path.exists(header):
        files.append(header)
    for f in list(files):
        for inc in re.findall(r'#include "systems/shared/(\w+)\.hpp"', open(f).read()):
            for ext in (".hpp", ".cpp"):
                p = os.path.join(root, "systems", "shared", inc + ext)
                if os.path.exists(p) and p not in files:
                    files.append(p)
    return files


def declared(texts):
    """Every F::field named in an access() body of these texts."""
    out = set()
    for t in texts:
        for m in re.finditer(r"Access\s+(?:\w+::)?access\(\)\s*(?:const)?\s*\{", t):
            depth, k = 1, m.end()
            while depth and k < len(t):
                depth += {"{": 1, "}": -1}.get(t[k], 0)
                k += 1
            out |= set(re.findall(r"\b(?:F|Field)::(\w+)", t[m.end():k]))
    return out


def strip_comments(t):
    t = re.sub(r"/\*.*?\*/", "", t, flags=re.S)
    t = re.sub(r"^\s*#include[^\n]*", "", t, flags=re.M)
    return re.sub(r"//[^\n]*", "", t)


def block_end(t, start):
    """The end of the brace block that holds position start."""
    depth = 0
    for k in range(start, len(t)):
        if t[k] == "{":
            depth += 1
        elif t[k] == "}":
            depth -= 1
            if depth < 0:
                return k
    return len(t)


def touched(texts):
    """(member, field) pairs of World the code touches, and the unmappable ones."""
    found = set()
    for t in texts:
        t = strip_comments(t)
        aliases = []   # (name, member, field, the span where the reference lives)
        for m in re.finditer(r"auto&\s+(\w+)\s*=\s*world\.(\w+)(?:\.(\w+))?\s*;", t):
            aliases.append((m.group(1), m.group(2), m.group(3), m.end(), block_end(t, m.end())))
        bare = re.sub(r"auto&\s+\w+\s*=\s*world\.\w+(?:\.\w+)?\s*;", "", t)
        for m in re.finditer(r"\bworld\.(\w+)(?:\.(\w+))?", bare):
            found.add((m.group(1), m.group(2)))
        for name, member, sub, begin, end in aliases:
            if sub is not None:
                found.add((member, sub))
                continue
            for m in re.finditer(r"(?<![\w.])" + re.escape(name) + r"\.(\w+)", t[begin:end]):
                found.add((member, m.group(1)))
    return found


def check(root):
    problems = []
    checked = 0
    for cpp in sorted(os.listdir(os.path.join(root, "systems"))):
        if not cpp.endswith(".cpp") or cpp in SKIP:
            continue
        files = sources_of(root, cpp)
        texts = [open(f).read() for f in files]
        decl = declared(texts)
        if not decl:
            problems.append(f"systems/{cpp}: no access() found")
            continue
        checked += 1
        for member, sub in sorted(touched(texts), key=str):
            field, known = field_of(member, sub)
            if not known:
                problems.append(f"systems/{cpp}: world.{member}.{sub}: no runtime::Field known for it "
                                f"(add it to FIELDS in {os.path.basename(__file__)})")
            elif field is not None:
                for f in (field,) if isinstance(field, str) else field:
                    if f not in decl:
                        problems.append(f"systems/{cpp}: touches world.{member}" + (f".{sub}" if sub else "")
                                        + f" (Field::{f}) but its access() does not declare it")
    return checked, problems


def self_test():
    """The check must catch an undeclared read."""
    text = """static runtime::Access access() { using F = runtime::Field; return {{F::radius}, {F::cell}}; }
    void X::operator()(components::World& world) const { const auto& pairs = world.pairs; f(pairs.normal); }"""
    decl = declared([text])
    bad = [s for s in touched([text]) if field_of(*s)[0] not in decl]
    assert decl == {"radius", "cell"}, decl
    assert bad == [("pairs", "normal")], bad


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    self_test()
    print("ok the check catches an undeclared read through a reference (pairs.normal)")
    checked, problems = check(root)
    for p in problems:
        print("FAIL", p)
    if problems:
        return 1
    print(f"ok every World field touched by the {checked} system files is declared")
    return 0


if __name__ == "__main__":
    sys.exit(main())

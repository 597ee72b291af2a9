"""suspflow_export: a run folder's snapshots in the formats other tools read.

    snapshots.xyz (extended XYZ, written by the apps; ASE reads it as it is)
      -> snapshots.gsd (HOOMD-blue's GSD: gsd.hoomd, MDAnalysis, OVITO), for a run made
         without output.gsd (with it, the engine writes snapshots.gsd itself, in the same
         convention, stamped with the time step)
    mdanalysis_universe(path): a GSD file in MDAnalysis with each frame's true box

GSD boxes are upper triangular (a1 along x, a2 in the xy plane): each frame's lattice
B = [a1 a2 a3] is split as B = Q R (Q a rotation, R upper triangular with a positive
diagonal), R gives the box (Lx, Ly, Lz, xy, xz, yz) and the positions are rotated by Q^T and
centred on the box. The box is the true deformed cell (Lees-Edwards, Kraynik-Reinelt or
mixed), rotated; fractional coordinates are unchanged. GSD stores float32.
"""
import math
import os

import numpy as np


class ExportError(Exception):
    """A snapshot file that cannot be read or written; the message names it."""


def read_snapshots(path):
    """[(lattice 3x3 with the vectors as columns, types, positions N x 3, radii, strain)]."""
    frames = []
    try:
        with open(path) as f:
            lines = f.read().split("\n")
    except OSError as e:
        raise ExportError(f"cannot read {path}: {e.strerror}") from None
    k = 0
    while k < len(lines) and lines[k].strip():
        try:
            n = int(lines[k])
            header = lines[k + 1]
            lattice = [float(x) for x in header.split('Lattice="', 1)[1].split('"', 1)[0].split()]
            strain = float(header.rsplit("strain=", 1)[1].split()[0])
            rows = [lines[k + 2 + i].split() for i in range(n)]
        except (ValueError, IndexError) as e:
            raise ExportError(f"{path}: frame at line {k + 1} is damaged ({e})") from None
        if len(lattice) != 9 or any(len(r) != 5 for r in rows):
            raise ExportError(f"{path}: frame at line {k + 1} is damaged (expected 9 lattice numbers and 5 columns)")
        basis = np.array(lattice).reshape(3, 3).T   # Lattice lists a1, a2, a3
        frames.append((basis, [r[0] for r in rows], np.array([[float(x) for x in r[1:4]] for r in rows]),
                       np.array([float(r[4]) for r in rows]), strain))
        k += 2 + n
    if not frames:
        raise ExportError(f"{path}: no frames")
    return frames


def upper_triangular(basis):
    """(Q, R) with basis = Q R, R upper triangular with a positive diagonal."""
    q, r = np.linalg.qr(basis)
    signs = np.sign(np.diag(r))
    signs[signs == 0] = 1
    return q * signs, (r.T * signs).T


def hoomd_box(r):
    """[Lx, Ly, Lz, xy, xz, yz] of an upper-triangular lattice R (HOOMD-blue's convention)."""
    return [r[0, 0], r[1, 1], r[2, 2], r[0, 1] / r[1, 1], r[0, 2] / r[2, 2], r[1, 2] / r[2, 2]]


def write_gsd(frames, path):
    import gsd.hoomd
    types = sorted({t for _, ts, _, _, _ in frames for t in ts})
    try:
        with gsd.hoomd.open(path, "wb") as out:
            for step, (basis, ts, x, radius, strain) in enumerate(frames):
                q, r = upper_triangular(basis)
                f = np.linalg.solve(basis, x.T)                 # fractional coordinates
                f -= np.floor(f)                                # in the primary cell
                s = gsd.hoomd.Snapshot()
                s.configuration.step = step
                s.configuration.box = hoomd_box(r)
                s.particles.N = len(ts)
                s.particles.types = types
                s.particles.typeid = [types.index(t) for t in ts]
                s.particles.position = (r @ (f - 0.5)).T        # HOOMD boxes are centred on the origin
                s.particles.diameter = 2 * radius
                s.log["suspflow/strain"] = np.array([strain], dtype=np.float64)
                out.append(s)
    except OSError as e:
        raise ExportError(f"cannot write {path}: {e.strerror}") from None


def export_gsd(run_dir, out=None):
    """RUN/snapshots.xyz -> out (default RUN/snapshots.gsd); returns (path, frames)."""
    frames = read_snapshots(os.path.join(run_dir, "snapshots.xyz"))
    path = out or os.path.join(run_dir, "snapshots.gsd")
    tmp = path + ".tmp"
    write_gsd(frames, tmp)
    os.replace(tmp, path)
    return path, len(frames)


def hoomd_vectors(box):
    """The lattice vectors a1, a2, a3 of a HOOMD box [Lx, Ly, Lz, xy, xz, yz]."""
    lx, ly, lz, xy, xz, yz = (float(v) for v in box)
    return [lx, 0.0, 0.0], [xy * ly, ly, 0.0], [xz * lz, yz * lz, lz]


def mdanalysis_universe(path):
    """An MDAnalysis Universe of a GSD file whose every frame has its true box.

    MDAnalysis 2.4 (Debian 12) takes a GSD box's tilt factors xy, xz, yz for cosines of the
    cell's angles, so the box it reads for a tilted frame is wrong (positions and types are
    right). This reads each frame's box with gsd.hoomd and sets it as the frame's dimensions."""
    import gsd.hoomd
    import MDAnalysis
    from MDAnalysis.lib.mdamath import triclinic_box
    universe = MDAnalysis.Universe(path)
    with gsd.hoomd.open(path, "rb") as trajectory:
        boxes = [triclinic_box(*(np.array(v) for v in hoomd_vectors(f.configuration.box))) for f in trajectory]

    def true_box(ts):
        ts.dimensions = boxes[ts.frame]
        return ts

    universe.trajectory.add_transformations(true_box)
    return universe


def angles_deg(basis):
    """The cell's (alpha, beta, gamma) in degrees, as crystallographic readers give them."""
    a, b, c = basis.T
    angle = lambda u, v: math.degrees(math.acos(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))))
    return angle(b, c), angle(a, c), angle(a, b)

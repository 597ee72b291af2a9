"""Predictor-corrector time stepping with frictional contacts (physics.md 5.1, 5.2, 8.2, 8.3,
optionally 8.5), written from docs/physics.md only.  Hydrodynamic units (gamma_dot_ref = 1)."""
import numpy as np
from spec_model import pair_update, solve_system


def contact_dicts(T):
    xi, sl = {}, {}
    for p in np.nonzero(T.contact)[0]:
        key = (int(T.I[p]), int(T.J[p]))
        xi[key] = T.xi[p].copy()
        sl[key] = bool(T.sliding[p])
    return xi, sl


def rel_velocity(T, sel, L, dV):
    """U_j* - U_i (total, image) and Omega-part per pair sel, from non-affine dV (N,6):
    U_j* - U_i = L r_ij + dU_j - dU_i (3.1, 3.2)."""
    I, J = T.I[sel], T.J[sel]
    return T.rvec[sel] @ L.T + dV[J, :3] - dV[I, :3]


def slip(n, ai, aj, relU, Oi, Oj):
    """5.2: Q . [U_j* - U_i - (a_i O_i + a_j O_j) x n]."""
    w = ai[:, None] * Oi + aj[:, None] * Oj
    v = relU - np.cross(w, n)
    return v - np.einsum('ij,ij->i', v, n)[:, None] * n


class Stepper:
    def __init__(self, X, radii, cell, params):
        self.rad = np.asarray(radii, float)
        self.P = params
        self.cell = cell
        self.X = cell.wrap(X) if False else np.array(X, float)   # positions used as given
        self.N = len(X)
        # t = 0: one pair update with dt = 0 (8.3)
        self.T = pair_update(self.X, self.rad, cell, params)
        self.c_last = 0.0
        self.margin = [1.0, 1.0]     # closest |h| and |h - h_max| seen by any pair update
        self._track(self.T)
        self.t = 0.0
        self.gamma = 0.0

    def _track(self, T):
        if len(T):
            self.margin[0] = min(self.margin[0], float(np.abs(T.h).min()))
            self.margin[1] = min(self.margin[1], float(np.abs(T.h - self.P.hmax).min()))

    def output_solve(self):
        """Zero-length step at the current state (8.3 output sampling)."""
        return solve_system(self.T, self.rad, self.cell, self.P, c=self.c_last)

    def step(self, dt):
        P, rad, N = self.P, self.rad, self.N
        T0, X, cell0 = self.T, self.X, self.cell
        L, Om = cell0.L, cell0.Om
        # 1. predictor solve
        c1 = dt if P.implicit else 0.0
        o1 = solve_system(T0, rad, cell0, P, c=c1)
        dVm = o1['dV'].reshape(N, 6)
        Um = X @ L.T + dVm[:, :3]
        # 2. clock and cell
        cell1 = cell0.copy()
        remap_due = cell1.advance(dt)
        # 3. predictor move
        Xp = X + Um * dt
        # 4. pair update at X' (no new pairs)
        xi0, sl0 = contact_dicts(T0)
        c0 = np.nonzero(T0.contact)[0]
        relU0 = rel_velocity(T0, c0, L, dVm)
        vs = slip(T0.n[c0], T0.ai[c0], T0.aj[c0], relU0,
                  Om + dVm[T0.I[c0], 3:], Om + dVm[T0.J[c0], 3:])
        xi_tr = {}
        for q, p in enumerate(c0):
            key = (int(T0.I[p]), int(T0.J[p]))
            xi_tr[key] = T0.xi[p] + vs[q] * dt
        T1 = pair_update(Xp, rad, cell1, P, candidates=(T0.I, T0.J), xi_trial=xi_tr,
                         prev_sliding=sl0, prev_xi=xi0)
        # index of each T1 pair in T0 (T1 is a subset of T0)
        pos0 = {k: q for q, k in enumerate(T0.keys())}
        m01 = np.array([pos0[k] for k in T1.keys()], dtype=int)
        # 5. corrector solve
        c1p = np.nonzero(T1.contact)[0]
        if P.implicit:
            c2 = 0.5 * dt
            p0 = m01[c1p]
            Vref = np.zeros((len(c1p), 12))
            Vref[:, 3:6] = Om + dVm[T1.I[c1p], 3:]
            Vref[:, 6:9] = T0.rvec[p0] @ L.T + dVm[T1.J[c1p], :3] - dVm[T1.I[c1p], :3]
            Vref[:, 9:12] = Om + dVm[T1.J[c1p], 3:]
        else:
            c2, Vref = 0.0, None
        o2 = solve_system(T1, rad, cell1, P, c=c2, Vref12=Vref)
        dVp = o2['dV'].reshape(N, 6)
        Up = Xp @ L.T + dVp[:, :3]
        # 6. corrector move, remap, wrap
        Xn = X + 0.5 * (Um + Up) * dt
        if remap_due:
            cell1.remap()
        Xn = cell1.wrap(Xn)
        # 7. pair update at X(t+dt): springs from their value at t, mean velocities, n(X')
        p0 = m01[c1p]
        relU = 0.5 * (T0.rvec[p0] @ L.T + dVm[T1.J[c1p], :3] - dVm[T1.I[c1p], :3]) \
            + 0.5 * (T1.rvec[c1p] @ L.T + dVp[T1.J[c1p], :3] - dVp[T1.I[c1p], :3])
        Obar = Om + 0.5 * (dVm[:, 3:] + dVp[:, 3:])
        vs = slip(T1.n[c1p], T1.ai[c1p], T1.aj[c1p], relU, Obar[T1.I[c1p]], Obar[T1.J[c1p]])
        xi_tr = {}
        base = {}
        for q, p in enumerate(c1p):
            key = (int(T1.I[p]), int(T1.J[p]))
            b = xi0.get(key, np.zeros(3))
            base[key] = b
            xi_tr[key] = b + vs[q] * dt
        T2 = pair_update(Xn, rad, cell1, P, candidates=None, xi_trial=xi_tr,
                         prev_sliding=sl0, prev_xi=base)
        self._track(T1)
        self._track(T2)
        self.X, self.cell, self.T = Xn, cell1, T2
        self.c_last = dt if P.implicit else 0.0
        self.t += dt
        self.gamma += dt
        return o1, o2

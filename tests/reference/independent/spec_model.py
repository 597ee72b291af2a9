"""Independent implementation of the suspflow model, written from docs/physics.md only.

Hydrodynamic units throughout (section 1): a = a_1 = 1, 6 pi eta0 = 1, gamma_dot_ref = 1,
so eps_dot = 1/2, F_R(0) = 1/rate, stiffnesses in F_H.  Dense linear algebra.

Unknown ordering (section 4.8): per particle (dUx, dUy, dUz, dOx, dOy, dOz).
"""
import math
import numpy as np
import scipy.linalg as sla

TH_STAR = math.atan((math.sqrt(5.0) - 1.0) / 2.0)          # 3.3 magic angle
EPS_P = math.log((3.0 + math.sqrt(5.0)) / 2.0)             # 3.3 period strain


# --------------------------------------------------------------------------- parameters
class Params:
    def __init__(self, rate, hmax=0.5, delta=1e-3, lam=0.02, drag=1.0,
                 kn=1e4, kt=5e3, tc=1e-3, mu_s=1.0, mu_d=1.0, implicit=False):
        self.rate = rate
        self.FR = 1.0 / rate          # F_R(0)/F_H (section 1)
        self.hmax = hmax
        self.delta = delta
        self.lam = lam
        self.drag = drag
        self.kn = kn
        self.kt = kt
        self.tc = tc
        self.mu_s = mu_s
        self.mu_d = mu_d
        self.implicit = implicit      # section 8.5 implicit springs (False: plain 8.3)

    @property
    def zeta_c(self):                 # 5.3
        return 4.0 * self.kn * self.tc if self.tc > 0 else 1.0 / self.delta

    @property
    def ell_c(self):
        return math.log(1.0 / self.delta)


# --------------------------------------------------------------------------- flows (section 2)
def flow_tensors(flow):
    """L (gamma_dot_ref = 1), E = D, Omega_inf, eigenframe d1, d2, d3."""
    if flow == 'shear':
        L = np.zeros((3, 3)); L[0, 1] = 1.0
        s = 1.0 / math.sqrt(2.0)
        d1 = np.array([s, s, 0.0]); d2 = np.array([-s, s, 0.0])
    elif flow == 'extension':
        L = np.diag([0.5, -0.5, 0.0])
        d1 = np.array([1.0, 0, 0]); d2 = np.array([0, 1.0, 0])
    else:
        raise ValueError(flow)
    d3 = np.cross(d1, d2)
    E = 0.5 * (L + L.T)
    W = 0.5 * (L - L.T)
    Om = np.array([W[2, 1], W[0, 2], W[1, 0]])   # W x = Om x x
    return L, E, Om, d1, d2, d3


# --------------------------------------------------------------------------- cells (section 3)
class Cell:
    def __init__(self, flow, Lx, Ly, Lz):
        self.flow = flow
        self.Lx, self.Ly, self.Lz = Lx, Ly, Lz
        self.L, self.E, self.Om, self.d1, self.d2, self.d3 = flow_tensors(flow)
        self.Delta = 0.0   # LE shift
        self.eps = 0.0     # KR strain since last remap
        if flow == 'extension':
            assert abs(Lx - Ly) <= 1e-12 * Lx, 'KR needs a square flow plane'

    def copy(self):
        c = Cell.__new__(Cell)
        c.__dict__.update(self.__dict__)
        return c

    def basis(self):
        """columns L1, L2, L3"""
        if self.flow == 'shear':
            return np.array([[self.Lx, self.Delta, 0.0],
                             [0.0, self.Ly, 0.0],
                             [0.0, 0.0, self.Lz]])
        L = self.Lx
        c, s = math.cos(TH_STAR), math.sin(TH_STAR)
        ee, em = math.exp(self.eps), math.exp(-self.eps)
        return np.array([[L * ee * c, -L * ee * s, 0.0],
                         [L * em * s, L * em * c, 0.0],
                         [0.0, 0.0, self.Lz]])

    def volume(self):
        return abs(np.linalg.det(self.basis()))

    def advance(self, dt):
        """8.2: gamma_dot_ref = 1 -> shear rate 1, eps_dot = 1/2. Returns True if a KR remap is due."""
        if self.flow == 'shear':
            self.Delta = (self.Delta + self.Ly * dt) % self.Lx
            return False
        self.eps += 0.5 * dt
        return abs(self.eps - EPS_P) <= 1e-12

    def remap(self):
        if self.flow == 'extension':
            self.eps = 0.0

    def wrap(self, X):
        X = np.array(X, dtype=float)
        if self.flow == 'shear':
            k = np.floor(X[:, 1] / self.Ly)
            X[:, 1] -= k * self.Ly
            X[:, 0] -= k * self.Delta
            X[:, 0] -= self.Lx * np.floor(X[:, 0] / self.Lx)
            X[:, 2] -= self.Lz * np.floor(X[:, 2] / self.Lz)
            return X
        B = self.basis()
        F = np.linalg.solve(B, X.T).T
        F -= np.floor(F)
        return F @ B.T

    def min_image(self, d):
        """d: (M,3) raw separations x_j - x_i; returns minimum-image vectors r = d + s."""
        d = np.array(d, dtype=float)
        if self.flow == 'shear':
            k = np.round(d[:, 1] / self.Ly)
            d[:, 1] -= k * self.Ly
            d[:, 0] -= k * self.Delta
            d[:, 0] -= self.Lx * np.round(d[:, 0] / self.Lx)
            d[:, 2] -= self.Lz * np.round(d[:, 2] / self.Lz)
            return d
        B = self.basis()
        F = np.linalg.solve(B, d.T).T
        F -= np.round(F)
        best = None
        bestn = None
        for m1 in (-1, 0, 1):
            for m2 in (-1, 0, 1):
                G = F.copy()
                G[:, 0] += m1
                G[:, 1] += m2
                R = G @ B.T
                n2 = np.einsum('ij,ij->i', R, R)
                if best is None:
                    best, bestn = R, n2
                else:
                    sel = n2 < bestn
                    best[sel] = R[sel]
                    bestn[sel] = n2[sel]
        return best


def kr_map_from_file(X, Lx, Ly, Lz):
    """frames.extension of the JSON files: f = x/L, x_KR = f1 L1(0) + f2 L2(0) + f3 L3."""
    c = Cell('extension', Lx, Ly, Lz)
    B = c.basis()
    F = X / np.array([Lx, Ly, Lz])
    return F @ B.T


# --------------------------------------------------------------------------- resistance (4.3, 4.4)
def _g(b):
    g = {}
    g['XA'] = 2 * b**2 / (1 + b)**3
    g['YA'] = 4 * b * (2 + b + 2 * b**2) / (15 * (1 + b)**3)
    g['YB'] = -b * (4 + b) / (5 * (1 + b)**2)
    g['YC'] = 2 * b / (5 * (1 + b))
    g['YC12'] = 4 * b**2 / (5 * (1 + b)**4)
    g['XG'] = 3 * b**2 / (1 + b)**3
    g['YG'] = b * (4 - b + 7 * b**2) / (10 * (1 + b)**3)
    g['YH'] = b * (2 - b) / (10 * (1 + b)**2)
    g['YH12'] = b**2 * (1 + 7 * b) / (20 * (1 + b)**2)
    g['XM'] = 6 * b**2 / (5 * (1 + b)**3)
    g['XM12'] = 6 * b**3 / (5 * (1 + b)**3)
    g['YM'] = 6 * b * (1 - b + 4 * b**2) / (25 * (1 + b)**3)
    g['YM12'] = 3 * b**2 * (7 - 10 * b + 7 * b**2) / (50 * (1 + b)**3)
    return g


def pair_coeffs(ai, aj):
    """Section 4.4 table. Returns dict family -> array (..., 4) in order ii, ij, ji, jj."""
    ai = np.asarray(ai, dtype=float); aj = np.asarray(aj, dtype=float)
    b = aj / ai
    g = _g(b); gp = _g(1.0 / b)
    st = lambda *c: np.stack(np.broadcast_arrays(*c), axis=-1)
    C = {}
    C['XA'] = st(ai * g['XA'], -ai * g['XA'], -ai * g['XA'], aj * gp['XA'])
    C['YA'] = st(ai * g['YA'], -ai * g['YA'], -ai * g['YA'], aj * gp['YA'])
    C['YB'] = st(2 / 3 * ai**2 * g['YB'], -2 / 3 * ai**2 * g['YB'],
                 2 / 3 * aj**2 * gp['YB'], -2 / 3 * aj**2 * gp['YB'])
    yc12 = (ai + aj)**3 / 6 * g['YC12']
    C['YC'] = st(4 / 3 * ai**3 * g['YC'], yc12, yc12, 4 / 3 * aj**3 * gp['YC'])
    C['XG'] = st(2 / 3 * ai**2 * g['XG'], -2 / 3 * ai**2 * g['XG'],
                 2 / 3 * aj**2 * gp['XG'], -2 / 3 * aj**2 * gp['XG'])
    C['YG'] = st(2 / 3 * ai**2 * g['YG'], -2 / 3 * ai**2 * g['YG'],
                 2 / 3 * aj**2 * gp['YG'], -2 / 3 * aj**2 * gp['YG'])
    C['YH'] = st(4 / 3 * ai**3 * g['YH'], 4 / 3 * ai**3 * g['YH12'],
                 4 / 3 * aj**3 * gp['YH12'], 4 / 3 * aj**3 * gp['YH'])
    xm12 = 10 / 9 * ai**3 * g['XM12']
    C['XM'] = st(10 / 9 * ai**3 * g['XM'], xm12, xm12, 10 / 9 * aj**3 * gp['XM'])
    ym12 = 10 / 9 * ai**3 * g['YM12']
    C['YM'] = st(10 / 9 * ai**3 * g['YM'], ym12, ym12, 10 / 9 * aj**3 * gp['YM'])
    return C


def cutoff_radius(ai, aj, hmax):
    """4.2 tracking range."""
    b = aj / ai
    abar = 0.5 * (ai + aj)
    return np.where((b > 0.5) & (b < 2.0), (2.0 + hmax) * abar,
                    ai + aj + hmax * np.minimum(ai, aj))


# --------------------------------------------------------------------------- small tensor helpers
def cross_mat(n):
    """(M,3) -> (M,3,3) with [n]x w = n x w."""
    M = np.zeros(n.shape[:-1] + (3, 3))
    M[..., 0, 1] = -n[..., 2]; M[..., 0, 2] = n[..., 1]
    M[..., 1, 0] = n[..., 2]; M[..., 1, 2] = -n[..., 0]
    M[..., 2, 0] = -n[..., 1]; M[..., 2, 1] = n[..., 0]
    return M


def sym_outer(a, b):
    return 0.5 * (a[:, :, None] * b[:, None, :] + b[:, :, None] * a[:, None, :])


# --------------------------------------------------------------------------- pair table
class PairTable:
    """Pairs i<j with geometry and contact state (section 5.1)."""

    def __init__(self, I, J, rvec, radii, params):
        self.I = np.asarray(I, dtype=int)
        self.J = np.asarray(J, dtype=int)
        self.rvec = np.asarray(rvec, dtype=float).reshape(-1, 3)
        self.r = np.linalg.norm(self.rvec, axis=1)
        self.n = self.rvec / self.r[:, None]
        ai = radii[self.I]; aj = radii[self.J]
        self.ai, self.aj = ai, aj
        self.abar = 0.5 * (ai + aj)
        self.h = self.r / self.abar - 2.0
        self.g = self.r - ai - aj
        self.contact = self.h <= 0.0
        self.lub = (self.h > 0.0) & (self.h < params.hmax)
        self.xi = np.zeros((len(self.I), 3))
        self.sliding = np.zeros(len(self.I), dtype=bool)
        hd = self.h + params.delta
        self.zeta = np.where(self.lub, 1.0 / np.where(self.lub, hd, 1.0), 0.0)
        self.ell = np.where(self.lub & (hd < 1.0), np.log(1.0 / np.where(self.lub, hd, 1.0)), 0.0)
        self.coef = pair_coeffs(ai, aj)

    def __len__(self):
        return len(self.I)

    def keys(self):
        return list(zip(self.I.tolist(), self.J.tolist()))


def search_pairs(X, radii, cell, params, candidates=None):
    """All pairs with r < r_c (candidates=None) or the candidate (I,J) still in range."""
    N = len(X)
    if candidates is None:
        I, J = np.triu_indices(N, 1)
    else:
        I, J = candidates
    d = X[J] - X[I]
    r = cell.min_image(d)
    rn = np.linalg.norm(r, axis=1)
    rc = cutoff_radius(radii[I], radii[J], params.hmax)
    sel = rn < rc
    return I[sel], J[sel], r[sel]


def pair_update(X, radii, cell, params, candidates=None, xi_trial=None, prev_sliding=None,
                prev_xi=None):
    """Section 5.1/5.2 pair update.  xi_trial: dict (i,j) -> trial spring (already advanced);
    prev_sliding: dict (i,j) -> sliding flag of the previous step; prev_xi: dict (i,j) -> spring
    at the start of the step (for the implicit re-sticking rule of 8.5)."""
    I, J, r = search_pairs(X, radii, cell, params, candidates)
    T = PairTable(I, J, r, radii, params)
    xi_trial = xi_trial or {}
    prev_sliding = prev_sliding or {}
    for p in np.nonzero(T.contact)[0]:
        key = (int(T.I[p]), int(T.J[p]))
        if params.mu_s == 0 and params.mu_d == 0:
            continue
        xi = np.array(xi_trial.get(key, np.zeros(3)), dtype=float)
        n = T.n[p]
        xi = xi - np.dot(xi, n) * n
        fn = params.kn * T.abar[p]**2 * (-T.h[p])
        kta = params.kt * T.abar[p]
        was_sliding = prev_sliding.get(key, False) if key in xi_trial else False
        limit = (params.mu_d if was_sliding else params.mu_s) * fn
        ft = kta * np.linalg.norm(xi)
        sliding = False
        if ft > limit:
            sliding = True
            if params.implicit and was_sliding and prev_xi is not None and key in prev_xi:
                xo = prev_xi[key]
                if np.dot(xi_trial[key] - xo, xo) < 0:
                    sliding = False   # 8.5 re-sticking: spring left at the cone's edge
            xi = xi * (params.mu_d * fn / ft)
        T.xi[p] = xi
        T.sliding[p] = sliding
    return T


# --------------------------------------------------------------------------- assembly (4.5-4.8, 5, 6, 7)
def pair_blocks(T, sel, zeta, ell):
    """12x12 pair resistance blocks (U_i, O_i, U_j, O_j) for pairs sel with gap functions zeta, ell."""
    n = T.n[sel]
    M = len(n)
    P = n[:, :, None] * n[:, None, :]
    Q = np.eye(3)[None] - P
    Nx = cross_mat(n)                  # n x w
    C = {k: v[sel] for k, v in T.coef.items()}
    Rb = np.zeros((M, 12, 12))
    idx = {('i', 'i'): 0, ('i', 'j'): 1, ('j', 'i'): 2, ('j', 'j'): 3}
    off = {'i': 0, 'j': 6}
    z = zeta[:, None, None]; l = ell[:, None, None]
    for (a, b), k in idx.items():
        kT = idx[(b, a)]
        A = z * C['XA'][:, k, None, None] * P + l * C['YA'][:, k, None, None] * Q
        Cc = l * C['YC'][:, k, None, None] * Q
        Bm = l * C['YB'][:, k, None, None] * (-Nx)          # torque on a from U_b: YB_ab (v x n)
        Bt = l * C['YB'][:, kT, None, None] * Nx            # force on a from O_b: YB_ba (n x w)
        ra, cb = off[a], off[b]
        Rb[:, ra:ra + 3, cb:cb + 3] = A
        Rb[:, ra:ra + 3, cb + 3:cb + 6] = Bt
        Rb[:, ra + 3:ra + 6, cb:cb + 3] = Bm
        Rb[:, ra + 3:ra + 6, cb + 3:cb + 6] = Cc
    return Rb


def scatter_pairs(Rmat, I, J, Rb):
    for p in range(len(I)):
        i6, j6 = 6 * I[p], 6 * J[p]
        B = Rb[p]
        Rmat[i6:i6 + 6, i6:i6 + 6] += B[:6, :6]
        Rmat[i6:i6 + 6, j6:j6 + 6] += B[:6, 6:]
        Rmat[j6:j6 + 6, i6:i6 + 6] += B[6:, :6]
        Rmat[j6:j6 + 6, j6:j6 + 6] += B[6:, 6:]


def scatter_vec(b, I, J, v12):
    for p in range(len(I)):
        b[6 * I[p]:6 * I[p] + 6] += v12[p, :6]
        b[6 * J[p]:6 * J[p] + 6] += v12[p, 6:]


def strain_forces(T, sel, E):
    """4.6: F^E, T^E on i and j, as (M,12)."""
    n = T.n[sel]
    C = {k: v[sel] for k, v in T.coef.items()}
    z = T.zeta[sel]; l = T.ell[sel]
    En = n @ E.T
    nEn = np.einsum('ij,ij->i', n, En)
    tang = En - nEn[:, None] * n
    nxEn = np.cross(n, En)
    out = np.zeros((len(n), 12))
    # alpha = i: XG_ii + XG_ji (entries 0, 2); alpha = j: XG_ij + XG_jj (1, 3)
    for off, (k1, k2) in ((0, (0, 2)), (6, (1, 3))):
        xg = C['XG'][:, k1] + C['XG'][:, k2]
        yg = C['YG'][:, k1] + C['YG'][:, k2]
        yh = C['YH'][:, k1] + C['YH'][:, k2]
        out[:, off:off + 3] = (z * xg * nEn)[:, None] * n + (2 * l * yg)[:, None] * tang
        out[:, off + 3:off + 6] = (2 * l * yh)[:, None] * nxEn
    return out


def stresslet_U(T, sel, dV12):
    """4.7 first line, summed over alpha = i, j, for pair velocities dV12 (M,12). Returns (M,3,3)."""
    n = T.n[sel]
    C = {k: v[sel] for k, v in T.coef.items()}
    z = T.zeta[sel]; l = T.ell[sel]
    P = n[:, :, None] * n[:, None, :]
    S = np.zeros((len(n), 3, 3))
    idx = {('i', 'i'): 0, ('i', 'j'): 1, ('j', 'i'): 2, ('j', 'j'): 3}
    off = {'i': 0, 'j': 6}
    for (a, b), k in idx.items():
        U = dV12[:, off[b]:off[b] + 3]
        O = dV12[:, off[b] + 3:off[b] + 6]
        nU = np.einsum('ij,ij->i', n, U)
        S += -(z * C['XG'][:, k] * nU)[:, None, None] * P
        S += -(2 * l * C['YG'][:, k])[:, None, None] * (sym_outer(n, U) - nU[:, None, None] * P)
        S += -(2 * l * C['YH'][:, k])[:, None, None] * sym_outer(n, np.cross(O, n))
    return S


def stresslet_E(T, sel, E):
    n = T.n[sel]
    C = {k: v[sel] for k, v in T.coef.items()}
    z = T.zeta[sel]; l = T.ell[sel]
    P = n[:, :, None] * n[:, None, :]
    En = n @ E.T
    nEn = np.einsum('ij,ij->i', n, En)
    xm = C['XM'].sum(axis=1); ym = C['YM'].sum(axis=1)
    return ((1.5 * z * xm * nEn)[:, None, None] * P
            + (2 * l * ym)[:, None, None] * (sym_outer(n, En) - nEn[:, None, None] * P))


def gather12(V, I, J):
    Vr = V.reshape(-1, 6)
    return np.concatenate([Vr[I], Vr[J]], axis=1)


def contact_K(T, sel, params):
    """8.5 linearised spring stiffness (M,12,12); tangential part for sticking contacts only."""
    n = T.n[sel]
    M = len(n)
    ai = T.ai[sel]; aj = T.aj[sel]; ab = T.abar[sel]
    Bn = np.zeros((M, 1, 12))
    Bn[:, 0, 0:3] = -n; Bn[:, 0, 6:9] = n
    P = n[:, :, None] * n[:, None, :]
    Q = np.eye(3)[None] - P
    Nx = cross_mat(n)
    Bt = np.zeros((M, 3, 12))
    Bt[:, :, 0:3] = -Q; Bt[:, :, 6:9] = Q
    Bt[:, :, 3:6] = ai[:, None, None] * Nx
    Bt[:, :, 9:12] = aj[:, None, None] * Nx
    K = (params.kn * ab)[:, None, None] * np.einsum('mki,mkj->mij', Bn, Bn)
    stick = (~T.sliding[sel]).astype(float)
    if params.mu_s != 0 or params.mu_d != 0:
        K += (params.kt * ab * stick)[:, None, None] * np.einsum('mki,mkj->mij', Bt, Bt)
    return K


def solve_system(T, radii, cell, params, c=0.0, Vref12=None):
    """Assemble R, b (split by origin), solve, and evaluate the stress of section 9.

    c, Vref12: implicit-spring parameters of 8.5 (c = 0: plain 8.3). Vref12 is the (Mc,12)
    total reference velocity (U_i, O_i, U_j*, O_j) of each contact pair (None = 0).
    Returns a dict with dV (total and by origin), stresses (hydro units sigma_tilde), pieces."""
    N = len(radii)
    L, E, Om = cell.L, cell.E, cell.Om
    V = cell.volume()
    R = np.zeros((6 * N, 6 * N))
    dg = np.empty(6 * N)
    for k in range(3):
        dg[k::6] = params.drag * radii
        dg[3 + k::6] = params.drag * 4.0 / 3.0 * radii**3
    R[np.arange(6 * N), np.arange(6 * N)] = dg

    lub = np.nonzero(T.lub)[0]
    con = np.nonzero(T.contact)[0]
    # lubrication
    Rl = pair_blocks(T, lub, T.zeta[lub], T.ell[lub])
    scatter_pairs(R, T.I[lub], T.J[lub], Rl)
    bH = np.zeros(6 * N)
    FE = strain_forces(T, lub, E)
    scatter_vec(bH, T.I[lub], T.J[lub], FE)
    # repulsion on every tracked pair (6)
    ai, aj = T.ai, T.aj
    fR = params.FR * ai * aj / (ai + aj) * np.where(T.g > 0, np.exp(-np.maximum(T.g, 0) / params.lam), 1.0)
    bR = np.zeros(6 * N)
    FR12 = np.zeros((len(T), 12))
    FR12[:, 0:3] = -fR[:, None] * T.n
    FR12[:, 6:9] = fR[:, None] * T.n
    scatter_vec(bR, T.I, T.J, FR12)
    # contacts (5.2, 5.3)
    Mc = len(con)
    zc = np.full(Mc, params.zeta_c); lc = np.full(Mc, params.ell_c)
    Rd = pair_blocks(T, con, zc, lc)
    scatter_pairs(R, T.I[con], T.J[con], Rd)
    nC = T.n[con]
    Vinf = np.zeros((Mc, 12))
    Vinf[:, 3:6] = Om
    Vinf[:, 6:9] = T.rvec[con] @ L.T
    Vinf[:, 9:12] = Om
    Faff = -np.einsum('mij,mj->mi', Rd, Vinf)
    fn = params.kn * T.abar[con]**2 * (-T.h[con])
    ft = (params.kt * T.abar[con])[:, None] * T.xi[con]
    Fs = np.zeros((Mc, 12))
    Fs[:, 0:3] = -fn[:, None] * nC + ft
    Fs[:, 6:9] = fn[:, None] * nC - ft
    Fs[:, 3:6] = T.ai[con][:, None] * np.cross(nC, ft)
    Fs[:, 9:12] = T.aj[con][:, None] * np.cross(nC, ft)
    bCs = np.zeros(6 * N); scatter_vec(bCs, T.I[con], T.J[con], Fs)
    bCa = np.zeros(6 * N); scatter_vec(bCa, T.I[con], T.J[con], Faff)
    bCk = np.zeros(6 * N)
    K = None
    FK = np.zeros((Mc, 12))
    if c != 0.0 and Mc:
        K = contact_K(T, con, params)
        dVinf = Vinf if Vref12 is None else Vinf - Vref12
        FK = -c * np.einsum('mij,mj->mi', K, dVinf)
        scatter_vec(bCk, T.I[con], T.J[con], FK)
        scatter_pairs(R, T.I[con], T.J[con], c * K)
    bC = bCs + bCa + bCk

    cf = sla.cho_factor(R, lower=True, check_finite=False)
    rhs = np.stack([bH, bC, bR, bCs, bCa + bCk], axis=1)
    sol = sla.cho_solve(cf, rhs, check_finite=False)
    dVH, dVC, dVR, dVCs, dVCa = sol.T
    dV = dVH + dVC + dVR

    # stress pieces (sigma_tilde, before 1/V except solvent)
    SE = stresslet_E(T, lub, E).sum(axis=0)
    SU = lambda dv: stresslet_U(T, lub, gather12(dv, T.I[lub], T.J[lub])).sum(axis=0)
    rv = T.rvec
    xFR = -(T.r * fR)[:, None, None] * (T.n[:, :, None] * T.n[:, None, :])
    xFR = xFR.sum(axis=0)
    dV12c = gather12(dV, T.I[con], T.J[con])
    Fd = -np.einsum('mij,mj->mi', Rd, Vinf + dV12c)         # dashpot, total velocities
    FKd = -np.einsum('mij,mj->mi', c * K, dV12c) if K is not None else np.zeros((Mc, 12))
    FCi_spring = Fs[:, 0:3]
    FCi_dash = Fd[:, 0:3]
    FCi_K = FK[:, 0:3] + FKd[:, 0:3]
    rc_ = rv[con]
    xF = lambda F: sym_outer(rc_, F).sum(axis=0) if Mc else np.zeros((3, 3))
    xF_spring = xF(FCi_spring)
    xF_dash = xF(FCi_dash)
    xF_K = xF(FCi_K)
    solvent = 2.0 * E / (6.0 * math.pi)
    SUH, SUC, SUR = SU(dVH), SU(dVC), SU(dVR)
    hydro = solvent + (SE + SUH) / V
    rep = (xFR + SUR) / V
    cont = (xF_spring + xF_dash + xF_K + SUC) / V
    out = dict(dV=dV, dVH=dVH, dVC=dVC, dVR=dVR, R=R, bH=bH, bC=bC, bR=bR,
               hydro=hydro, repulsive=rep, contact=cont, total=hydro + rep + cont,
               xF_spring=xF_spring / V, xF_dashpot=(xF_dash + xF_K) / V,
               SU_contact=SUC / V, SU_springs=SU(dVCs) / V, SU_dashaff=SU(dVCa) / V,
               SU_all=(SE + SUH + SUC + SUR) / V, xFR=xFR / V, volume=V,
               n_tracked=len(T), n_lub=len(lub), n_contacts=Mc,
               n_sliding=int(T.sliding[con].sum()))
    return out


# --------------------------------------------------------------------------- output units (1, 10)
def to_output(sig_tilde):
    """sigma/(eta0 eps_dot) = 12 pi sigma_tilde."""
    return 12.0 * math.pi * sig_tilde


def response(sig, cell):
    """sig in sigma/(eta0 eps_dot). Section 10 projections (eps_dot = 1 in these units)."""
    d1, d2, d3 = cell.d1, cell.d2, cell.d3
    Dh = np.outer(d1, d1) - np.outer(d2, d2)
    Eh = -0.5 * (np.outer(d1, d1) + np.outer(d2, d2)) + np.outer(d3, d3)
    G3 = np.outer(d1, d2) + np.outer(d2, d1)
    kappa = np.sum(sig * Dh) / 2.0
    lam0 = 2.0 * np.sum(sig * Eh) / 3.0
    lam3 = np.sum(sig * G3) / 2.0
    p = -np.trace(sig) / 3.0
    return dict(kappa=kappa, lambda0=lam0, lambda3=lam3, p=p,
                phi_deg=math.degrees(0.5 * math.atan2(lam3, kappa)),
                sigma_d1d3=float(d1 @ sig @ d3), sigma_d2d3=float(d2 @ sig @ d3))


def read_conf(path):
    rows = []
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s or s.startswith('#'):
                continue
            rows.append([float(x) for x in s.split()])
    box = rows[0]
    A = np.array(rows[1:])
    return np.array(box), A[:, :3].copy(), A[:, 3].copy()

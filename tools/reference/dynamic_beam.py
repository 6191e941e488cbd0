#!/usr/bin/env python3
"""Independent reference: dynamic small-rotation Euler-Bernoulli cantilever with a
moving stress-free curvature (clamp-fed wetting front), vs. the quasi-static model.

Model (SI)
----------
Strip L = 20 mm, width w = 4 mm, clamped at x = 0, free at x = L.
Paper h_p = 220 um, E_dry = 286 MPa, E_wet = 20 MPa, eps_max = 0.008 (wet only),
basis weight 85 g/m^2, porosity 0.75; tape 58 um, 300 MPa, 1440 kg/m^3; water 998.2.
Binary saturation: wet on [0, l(t)], l = sqrt(psi t) (until l = L), dry beyond.

  kappa_h = 6 de (1+m)^2 / (h [3(1+m)^2 + (1+mn)(m^2 + 1/(mn))])   (wet; 0 dry)
            layer 1 = wet paper, 2 = tape, m = h1/h2, n = E1/E2, h = h1 + h2
  EI      = w (D - S^2/A),  A = sum E_i h_i, S = sum E_i (z1^2-z0^2)/2,
            D = sum E_i (z1^3 - z0^3)/3   (paper with E_dry or E_wet)
  m(x)    = w (0.085 + 1440*58e-6 + 998.2*0.75*220e-6 * a)
  (EI (w'' - kappa_h))'' + m w_tt + c w_t = 0,  c = 2 zeta omega1 m,
  omega1  = 1.8751^2 sqrt(EI_wet / (m_wet L^4))  (uniform fully wet cantilever).

Discretisation
--------------
Cubic Hermite elements, consistent mass (integrated exactly, the element holding
the front split at the front).  Three measures make the fixed-mesh solution
converge although the front moves through elements and the curvature jumps
there (EI jumps by 5.8x, kappa_h from 43 to 0):

1. Front element stiffness: flexibility-based (linear internal moment,
   kappa = M/EI exactly, F = h int b b^T / EI, K = T^T F^-1 T).  It equals the
   Hermite stiffness for uniform EI and is exact for nodal loads with the EI
   jump; the Hermite stiffness of that element is O(h) too stiff.
2. Load: instead of the consistent f = int EI kappa_h N'' (whose static
   solution K^-1 f is the Ritz projection of the exact quasi-static shape, with
   kinks in time at every node crossing -> spurious velocity kicks), the load is
   f = K(t) Pi(t), Pi = L2 projection onto the FE space of the exact quasi-static
   deflection w_qs = kappa_h (min(x,l) x - min(x,l)^2/2).  Pi is C^4 in l.
   Since EI (w_qs'' - kappa_h) = 0, the elastic force K (u - Pi) acts on the
   dynamic part only, as in the continuum.
3. Travel: the curvature is recovered from equilibrium, kappa = kappa_h + M/EI,
   M(x) = -int_x^L (s - x) m (w_tt + c0 w_t) ds (free end M = V = 0), from the FE
   acceleration and velocity fields, with exact piecewise polynomial integrals
   (pieces split at the front); then theta = int kappa, z = int sin(theta)
   (5-point Gauss per piece).  For m = c = 0 this is the arc formula exactly.
   The small-rotation tip deflection is w(L) = int theta.

The plain Galerkin FE (consistent load, Hermite front element, z from w_h'') is
kept as options (load="consistent", front="hermite") and its static O(h) error
is printed (static_check).

Time integration: Newmark average acceleration (beta = 1/4, gamma = 1/2), matrices
re-assembled every step (M(t), C(t) = c0 M(t), K(t), f(t); the equation is used
as written, m w_tt: the absorbed water brings no momentum flux), a(0) = 0.
The sqrt(t) start (infinite front speed at t = 0) excites the higher bending
modes with tip amplitudes ~ n^-3 (tens of um for mode 2); under mass-
proportional damping every mode decays only as exp(-zeta omega1 t), so their
phase must be resolved: dt(t) = min(T1/200, (T1/spp) exp(zeta omega1 t / 2)),
spp = 12800 (production), and every case is re-run with spp = 6400 to give
the quoted uncertainty.  Mesh: 40 elements (20..80 agree to < 1e-5 with the
measures above).

Quasi-static reference: z_qs(l) = R (1 - cos(l/R)) + (L-l) sin(l/R), R = 1/kappa_h.

Actuation: first time z >= gap (3 mm); between steps the crossing is located on
the quadratic through three consecutive step values.  Max travel: largest step
value over [0, t_full + 40 T1].

Optional: --bmac PATH runs that binary (fidelity = full) on every case, design
files in a fresh /tmp directory, and stores the comparison under "bmac_probe".
--quick: coarse settings, writes dynamic_beam_quick.json.

Writes dynamic_beam.json beside this file.
"""
import json
import math
import os
import sys
import time

import numpy as np
from scipy.linalg import solveh_banded, cholesky_banded, cho_solve_banded
from scipy.linalg.lapack import dpbsv
from scipy.optimize import brentq

# ----------------------------------------------------------------- parameters
L = 20e-3
WIDTH = 4e-3
H_P, E_DRY, E_WET, EPS = 220e-6, 286e6, 20e6, 0.008
BASIS, POROSITY = 0.085, 0.75
H_T, E_T, RHO_T = 58e-6, 300e6, 1440.0
RHO_W = 998.2
GAP = 3e-3


def timoshenko_kappa(E1, h1, E2, h2, de):
    m = h1 / h2
    n = E1 / E2
    h = h1 + h2
    return 6 * de * (1 + m) ** 2 / (h * (3 * (1 + m) ** 2 + (1 + m * n) * (m * m + 1 / (m * n))))


def bending_stiffness(E_paper):
    layers = [(E_paper, 0.0, H_P), (E_T, H_P, H_P + H_T)]
    A = sum(E * (z1 - z0) for E, z0, z1 in layers)
    S = sum(E * (z1 ** 2 - z0 ** 2) / 2 for E, z0, z1 in layers)
    D = sum(E * (z1 ** 3 - z0 ** 3) / 3 for E, z0, z1 in layers)
    return WIDTH * (D - S * S / A)


KAPPA = timoshenko_kappa(E_WET, H_P, E_T, H_T, EPS)
EI_WET = bending_stiffness(E_WET)
EI_DRY = bending_stiffness(E_DRY)
M_DRY = WIDTH * (BASIS + RHO_T * H_T)
M_WET = WIDTH * (BASIS + RHO_T * H_T + RHO_W * POROSITY * H_P)
BL1 = 1.8751040687119611 ** 2      # first root of cos x cosh x = -1, squared
OMEGA1 = BL1 * math.sqrt(EI_WET / (M_WET * L ** 4))
OMEGA1_DRY = BL1 * math.sqrt(EI_DRY / (M_DRY * L ** 4))
T1 = 2 * math.pi / OMEGA1


def z_qs(l):
    R = 1.0 / KAPPA
    return R * (1 - math.cos(l / R)) + (L - l) * math.sin(l / R)


def w_qs_small(l):
    return KAPPA * (l * l / 2 + l * (L - l))


ZQS_MAX = z_qs(L)
L_ACT = brentq(lambda l: z_qs(l) - GAP, 0.0, L, xtol=1e-16, rtol=1e-15)
L_ACT_SMALL = brentq(lambda l: w_qs_small(l) - GAP, 0.0, L, xtol=1e-16, rtol=1e-15)


def t_qs(psi):
    return L_ACT ** 2 / psi


# ----------------------------------------------------------------- elements
GX, GW = np.polynomial.legendre.leggauss(4)     # exact to degree 7
ZX, ZW = np.polynomial.legendre.leggauss(6)     # for the sin(theta) integral


def shape(xi, h):
    xi = np.asarray(xi, dtype=float)
    N = np.array([1 - 3 * xi ** 2 + 2 * xi ** 3, h * (xi - 2 * xi ** 2 + xi ** 3),
                  3 * xi ** 2 - 2 * xi ** 3, h * (-xi ** 2 + xi ** 3)])
    dN = np.array([(-6 * xi + 6 * xi ** 2) / h, 1 - 4 * xi + 3 * xi ** 2,
                   (6 * xi - 6 * xi ** 2) / h, -2 * xi + 3 * xi ** 2])
    d2N = np.array([(-6 + 12 * xi) / h ** 2, (-4 + 6 * xi) / h,
                    (6 - 12 * xi) / h ** 2, (-2 + 6 * xi) / h])
    return N, dN, d2N


def sub_matrices(a, b, h, EI, m, kap):
    """Exact integrals over xi in [a, b] of one element of length h."""
    if b <= a:
        return np.zeros((4, 4)), np.zeros((4, 4)), np.zeros(4)
    xi = a + (b - a) * (GX + 1) / 2
    wt = GW * (b - a) / 2 * h
    N, _, B = shape(xi, h)
    K = EI * (B * wt) @ B.T
    M = m * (N * wt) @ N.T
    f = EI * kap * (B @ wt)
    return K, M, f


def poly_partials(h, EI, m, kap):
    """Coefficients c_k with int_0^s (...) dxi = sum_k c_k s^k (exact: integrands are
    polynomials in xi), for K (k = 1..3), M (k = 1..7) and f (k = 1..2)."""
    # B = B0 + B1 xi ; N = sum_p Np xi^p
    B0 = np.array([-6 / h ** 2, -4 / h, 6 / h ** 2, -2 / h])
    B1 = np.array([12 / h ** 2, 6 / h, -12 / h ** 2, 6 / h])
    Np = [np.array([1, 0, 0, 0.0]), np.array([0, h, 0, 0.0]),
          np.array([-3, -2 * h, 3, -h]), np.array([2, h, -2, h])]
    Kc = np.zeros((8, 4, 4))
    Mc = np.zeros((8, 4, 4))
    fc = np.zeros((8, 4))
    Kc[1] = EI * h * np.outer(B0, B0)
    Kc[2] = EI * h * (np.outer(B0, B1) + np.outer(B1, B0)) / 2
    Kc[3] = EI * h * np.outer(B1, B1) / 3
    for p in range(4):
        for q in range(4):
            Mc[p + q + 1] += m * h * np.outer(Np[p], Np[q]) / (p + q + 1)
    fc[1] = EI * kap * h * B0
    fc[2] = EI * kap * h * B1 / 2
    return Kc, Mc, fc


def solve_spd_banded(ab, b):
    _, x, info = dpbsv(ab, b, lower=0, overwrite_ab=0, overwrite_b=0)
    if info != 0:
        raise RuntimeError("dpbsv info %d" % info)
    return x


class Beam:
    def __init__(self, nel):
        self.nel = nel
        self.h = h = L / nel
        self.ndof = 2 * nel
        self.Kw, self.Mw, self.fw = sub_matrices(0, 1, h, EI_WET, M_WET, KAPPA)
        self.Kd, self.Md, _ = sub_matrices(0, 1, h, EI_DRY, M_DRY, 0.0)
        self.Kcw, self.Mcw, self.fcw = poly_partials(h, EI_WET, M_WET, KAPPA)
        self.Kcd, self.Mcd, _ = poly_partials(h, EI_DRY, M_DRY, 0.0)
        self.dKc = self.Kcw - self.Kcd       # K(s) - K_dry = sum_k dKc[k] s^k
        self.dMc = self.Mcw - self.Mcd
        # scatter indices into upper banded storage (u = 3) per element
        self.scatter = []
        for e in range(nel):
            dofs = [2 * e - 2, 2 * e - 1, 2 * e, 2 * e + 1]
            rows, cols, ii, jj = [], [], [], []
            for i in range(4):
                for j in range(4):
                    gi, gj = dofs[i], dofs[j]
                    if gi >= 0 and gj >= 0 and gi <= gj:
                        rows.append(3 + gi - gj)
                        cols.append(gj)
                        ii.append(i)
                        jj.append(j)
            fdofs = [k for k in range(4) if dofs[k] >= 0]
            self.scatter.append((np.array(rows), np.array(cols), np.array(ii), np.array(jj),
                                 np.array(fdofs), np.array([dofs[k] for k in fdofs])))
        # base matrices with the first k elements wet, the rest dry
        Kb = np.zeros((4, self.ndof))
        Mb = np.zeros((4, self.ndof))
        fb = np.zeros(self.ndof)
        for e in range(nel):
            self.add(Kb, self.Kd, e)
            self.add(Mb, self.Md, e)
        self.Kbase, self.Mbase, self.fbase = [Kb.copy()], [Mb.copy()], [fb.copy()]
        for e in range(nel):
            self.add(Kb, self.Kw - self.Kd, e)
            self.add(Mb, self.Mw - self.Md, e)
            self.addv(fb, self.fw, e)
            self.Kbase.append(Kb.copy())
            self.Mbase.append(Mb.copy())
            self.fbase.append(fb.copy())
        # recovery quadratures and the power-basis coefficients of N (N_i = sum Npm[i,p] xi^p)
        self.Npm = np.array([[1, 0, -3, 2], [0, h, -2 * h, h], [0, 0, 3, -2], [0, 0, -h, h]], float)
        gx, gw = np.polynomial.legendre.leggauss(3)
        self.g3x, self.g3w = (gx + 1) / 2, gw / 2
        self.g4x, self.g4w = (GX + 1) / 2, GW / 2
        x5, w5 = np.polynomial.legendre.leggauss(5)
        self.x5, self.w5 = (x5 + 1) / 2, w5 / 2
        self.V5 = self.x5[None, :] ** np.arange(7)[:, None]        # (7, 5)
        self.p1 = np.arange(4) + 1.0
        self.p2 = np.arange(4) + 2.0
        ox, ow = np.polynomial.legendre.leggauss(4)
        self.oq, self.ow = ((ox + 1) / 2)[None, :], (ow / 2)[None, :]
        # unweighted consistent mass (for the L2 projection of the exact
        # quasi-static shape), factorised once
        _, M0e, _ = sub_matrices(0, 1, h, 0.0, 1.0, 0.0)
        M0 = np.zeros((4, self.ndof))
        for e in range(nel):
            self.add(M0, M0e, e)
        self.M0c = cholesky_banded(M0)
        Nq, _, _ = shape(self.g4x, h)
        self.Nq = Nq                                   # (4, 4): N_i at the 4 Gauss points
        # shape-function slopes at the z-quadrature points
        self.zxi = (ZX + 1) / 2
        _, dN, _ = shape(self.zxi, h)
        self.dN = dN                                   # (4, nq)
        self.zw = ZW / 2 * h
        self.xq = (np.arange(nel)[:, None] + self.zxi[None, :]) * h   # (nel, nq)

    def add(self, ab, E, e):
        r, c, ii, jj, _, _ = self.scatter[e]
        ab[r, c] += E[ii, jj]

    def addv(self, v, fe, e):
        _, _, _, _, fl, fg = self.scatter[e]
        v[fg] += fe[fl]

    def k_force_based(self, s):
        """Exact (flexibility-based) stiffness of an element whose EI jumps from
        EI_wet to EI_dry at xi = s: linear internal moment, kappa = M/EI,
        F = h [[int (1-xi)^2/EI, -int xi(1-xi)/EI], [-.., int xi^2/EI]],
        K = T^T F^-1 T with the chord-rotation map T.  Equals the Hermite
        stiffness for uniform EI."""
        h = self.h
        iw, idr = 1.0 / EI_WET, 1.0 / EI_DRY
        r = 1.0 - s
        Iaa = (1 - r ** 3) / 3 * iw + r ** 3 / 3 * idr
        Ibb = s ** 3 / 3 * iw + (1 - s ** 3) / 3 * idr
        Iab = (s * s / 2 - s ** 3 / 3) * iw + (1.0 / 6 - s * s / 2 + s ** 3 / 3) * idr
        F = h * np.array([[Iaa, -Iab], [-Iab, Ibb]])
        T = np.array([[1 / h, 1.0, -1 / h, 0.0], [1 / h, 0.0, -1 / h, 1.0]])
        return T.T @ np.linalg.solve(F, T)

    def assemble(self, l, front="force"):
        """Banded K, M (upper, u=3) and load f for front position l.
        front: "force" = flexibility-based stiffness for the element holding the
        front (represents the curvature jump exactly); "hermite" = Hermite
        stiffness integrated exactly (cannot carry the jump: O(h) stiffening)."""
        nel, h = self.nel, self.h
        if l >= L:
            return self.Kbase[nel], self.Mbase[nel], self.fbase[nel], nel, 1.0
        k = min(int(l / h), nel - 1)
        s = l / h - k
        if s <= 0.0:
            return self.Kbase[k], self.Mbase[k], self.fbase[k], k, 0.0
        K = self.Kbase[k].copy()
        M = self.Mbase[k].copy()
        f = self.fbase[k].copy()
        sp = s ** np.arange(8)
        if front == "force":
            self.add(K, self.k_force_based(s) - self.Kd, k)
        else:
            self.add(K, np.tensordot(sp, self.dKc, 1), k)
        self.add(M, np.tensordot(sp, self.dMc, 1), k)
        self.addv(f, sp @ self.fcw, k)
        return K, M, f, k, s

    def projected_qs(self, l):
        """L2 projection onto the FE space of the exact quasi-static deflection
        w_qs(x) = kappa_h (m x - m^2/2), m = min(x, l) (quadratic on the wet part,
        linear beyond), integrated exactly (pieces split at the front)."""
        nel, h = self.nel, self.h
        s = np.clip(l / h - np.arange(nel), 0.0, 1.0)[:, None]
        xi = np.concatenate((s * self.g4x, s + (1 - s) * self.g4x), axis=1)      # (nel, 8)
        wq = np.concatenate((s * self.g4w, (1 - s) * self.g4w), axis=1) * h
        x = (np.arange(nel)[:, None] + xi) * h
        mn = np.minimum(x, l)
        wqs = KAPPA * (mn * x - mn * mn / 2)
        Nx = np.stack((1 - 3 * xi ** 2 + 2 * xi ** 3, h * (xi - 2 * xi ** 2 + xi ** 3),
                       3 * xi ** 2 - 2 * xi ** 3, h * (-xi ** 2 + xi ** 3)), axis=2)  # (nel, 8, 4)
        Qe = np.einsum("ep,epi->ei", wq * wqs, Nx)
        Qf = np.zeros(2 * nel + 2)
        Qf[:-2] += Qe[:, 0:2].ravel()
        Qf[2:] += Qe[:, 2:4].ravel()
        return cho_solve_banded((self.M0c, False), Qf[2:])

    # ---- equilibrium recovery of the moment and the exact centreline -------------
    def recover(self, a, v, c0, l):
        """Tip travel z(L) and small-rotation w(L) from the curvature
        kappa = kappa_h + M/EI, with the bending moment M recovered exactly from
        equilibrium, M(x) = -int_x^L (s - x) q(s) ds, q = m (w_tt + c0 w_t) the
        FE inertia + damping load (free end M = V = 0).  EI, m, kappa_h are
        piecewise constant with the jump at the front; all integrals are exact
        on each piece except the final int sin(theta) (Gauss, 4 points/piece)."""
        nel, h = self.nel, self.h
        g = a + c0 * v
        G = np.zeros(2 * nel + 2)
        G[2:] = g
        Ge = np.stack((G[0:-2:2], G[1:-2:2], G[2::2], G[3::2]), axis=1)   # (nel, 4)
        c = Ge @ self.Npm                                     # (nel, 4): P = sum c_p xi^p
        s = np.clip(l / h - np.arange(nel), 0.0, 1.0)        # wet fraction of each element
        ma, mb = M_WET, M_DRY
        pw = np.arange(4)
        sp1 = s[:, None] ** (pw + 1)
        sp2 = s[:, None] ** (pw + 2)
        Q0 = np.sum(c * (ma * sp1 + mb * (1 - sp1)) / (pw + 1), axis=1)
        Q1 = np.sum(c * (ma * sp2 + mb * (1 - sp2)) / (pw + 2), axis=1)
        V = np.zeros(nel + 1)
        V[:-1] = h * np.cumsum(Q0[::-1])[::-1]
        Mn = np.zeros(nel + 1)
        Mn[:-1] = -np.cumsum((h * V[1:] + h * h * Q1)[::-1])[::-1]

        def moment(xi):
            # xi: (nel, ...) local coordinates; returns M(xi) per element
            shp = xi.shape
            X = xi.reshape(nel, -1)
            S = np.broadcast_to(s[:, None], X.shape)
            mx = np.maximum(X, S)
            I = np.zeros_like(X)
            for p in range(4):
                Gb = (1 - mx ** (p + 2)) / (p + 2) - X * (1 - mx ** (p + 1)) / (p + 1)
                Ga = (mx ** (p + 2) - X ** (p + 2)) / (p + 2) - X * (mx ** (p + 1) - X ** (p + 1)) / (p + 1)
                I += c[:, p:p + 1] * (mb * Gb + ma * Ga)
            M = Mn[1:, None] - (1 - X) * h * V[1:, None] - h * h * I
            return M.reshape(shp)

        def int_kappa(A, B, wet):
            # exact int_A^B kappa dxi on one piece (3-point Gauss, M is degree 5)
            xi = A[..., None] + (B - A)[..., None] * self.g3x
            M = moment(xi)
            if wet:
                k = KAPPA + M / EI_WET
            else:
                k = M / EI_DRY
            return np.sum(k * self.g3w, axis=-1) * (B - A)

        S1 = s[:, None]
        ones = np.ones_like(S1)
        zero = np.zeros_like(S1)
        # node slopes
        dth = h * (int_kappa(zero, S1, True) + int_kappa(S1, ones, False))[:, 0]
        thn = np.concatenate(([0.0], np.cumsum(dth)))
        # outer points: nq on [0, s] and nq on [s, 1]
        xo = np.concatenate((S1 * self.oq, S1 + (1 - S1) * self.oq), axis=1)
        wo = np.concatenate((S1 * self.ow, (1 - S1) * self.ow), axis=1) * h
        lo = np.minimum(xo, S1)
        th = thn[:-1, None] + h * (int_kappa(np.zeros_like(xo), lo, True)
                                   + int_kappa(lo, xo, False))
        return float(np.sum(wo * np.sin(th))), float(np.sum(wo * th))

    def recover_fast(self, a, v, c0, l):
        """Same quantity as recover(), with the polynomial algebra done in closed
        form (moment: degree 5, slope: degree 6 per piece); sin(theta) is
        integrated with 5-point Gauss per piece."""
        nel, h = self.nel, self.h
        G = np.zeros(2 * nel + 2)
        G[2:] = a + c0 * v
        Ge = np.stack((G[0:-2:2], G[1:-2:2], G[2::2], G[3::2]), axis=1)
        c = Ge @ self.Npm                                     # (nel, 4)
        s = np.clip(l / h - np.arange(nel), 0.0, 1.0)
        ma, mb = M_WET, M_DRY
        sp1 = s[:, None] ** self.p1
        sp2 = s[:, None] ** self.p2
        Q0 = np.sum(c * (ma * sp1 + mb * (1 - sp1)) / self.p1, axis=1)
        Q1 = np.sum(c * (ma * sp2 + mb * (1 - sp2)) / self.p2, axis=1)
        V = np.zeros(nel + 1)
        V[:-1] = h * np.cumsum(Q0[::-1])[::-1]
        Mn = np.zeros(nel + 1)
        Mn[:-1] = -np.cumsum((h * V[1:] + h * h * Q1)[::-1])[::-1]
        wet = s >= 1.0
        me = np.where(wet, ma, mb)
        EIe = np.where(wet, EI_WET, EI_DRY)
        ke = np.where(wet, KAPPA, 0.0)
        A1 = h * V[1:]
        A0 = Mn[1:] - A1
        hm = h * h * me
        coef = np.zeros((nel, 6))
        coef[:, 0] = A0 - hm * np.sum(c / self.p2, axis=1)
        coef[:, 1] = A1 + hm * np.sum(c / self.p1, axis=1)
        coef[:, 2:] = -hm[:, None] * c / (self.p1 * self.p2)
        # slope polynomial increments: th(xi) = th_e + sum_j tc[j] xi^j, j = 1..6
        tc = np.zeros((nel, 7))
        tc[:, 1:] = h * coef / (EIe[:, None] * np.arange(1, 7))
        tc[:, 1] += h * ke
        dth = tc.sum(axis=1)
        k = int(min(l / h, nel - 1))
        sk = s[k]
        front = 0.0 < sk < 1.0
        if front:
            ck = c[k]
            p1, p2 = self.p1, self.p2
            # wet piece moment coefficients (xi < s)
            cw = np.zeros(6)
            cw[0] = (Mn[k + 1] - h * V[k + 1]
                     - h * h * (mb * np.sum(ck * (1 - sk ** p2) / p2)
                                + ma * np.sum(ck * sk ** p2 / p2)))
            cw[1] = (h * V[k + 1]
                     + h * h * (mb * np.sum(ck * (1 - sk ** p1) / p1)
                                + ma * np.sum(ck * sk ** p1 / p1)))
            cw[2:] = -h * h * ma * ck / (p1 * p2)
            cd = coef[k].copy()
            cd[0] = Mn[k + 1] - h * V[k + 1] - h * h * mb * np.sum(ck / p2)
            cd[1] = h * V[k + 1] + h * h * mb * np.sum(ck / p1)
            cd[2:] = -h * h * mb * ck / (p1 * p2)
            tw = np.zeros(7)
            tw[1:] = h * cw / (EI_WET * np.arange(1, 7))
            tw[1] += h * KAPPA
            td = np.zeros(7)
            td[1:] = h * cd / (EI_DRY * np.arange(1, 7))
            pw7 = np.arange(7)
            th_s = np.sum(tw * sk ** pw7)                     # increment to xi = s
            dth[k] = th_s + np.sum(td * (1 - sk ** pw7))
        thn = np.concatenate(([0.0], np.cumsum(dth)))
        th = thn[:-1, None] + tc @ self.V5                    # (nel, 5)
        zsum = h * (np.sin(th) @ self.w5)
        wsum = h * (th @ self.w5)
        if front:
            xa = sk * self.x5
            xb = sk + (1 - sk) * self.x5
            tha = thn[k] + (xa[:, None] ** pw7) @ tw
            thb = thn[k] + th_s + (xb[:, None] ** pw7 - sk ** pw7) @ td
            zsum[k] = h * (sk * (np.sin(tha) @ self.w5) + (1 - sk) * (np.sin(thb) @ self.w5))
            wsum[k] = h * (sk * (tha @ self.w5) + (1 - sk) * (thb @ self.w5))
        return float(zsum.sum()), float(wsum.sum())

    @staticmethod
    def matvec(ab, x):
        y = ab[3] * x
        for k in (1, 2, 3):
            d = ab[3 - k, k:]
            y[:-k] += d * x[k:]
            y[k:] += d * x[:-k]
        return y

    def nodal(self, d):
        W = np.concatenate(([0.0], d[0::2]))
        TH = np.concatenate(([0.0], d[1::2]))
        return W, TH

    def slope_q(self, W, TH):
        return np.stack((W[:-1], TH[:-1], W[1:], TH[1:]), axis=1) @ self.dN

    def travel(self, d, l, k, s, base_exact):
        """z(L) from theta = base + d'  (base: exact quasi-static slope kappa*min(x,l)
        if base_exact, else 0); d are the reduced DOFs of the FE field added."""
        W, TH = self.nodal(d)
        th = self.slope_q(W, TH)
        if base_exact:
            th = th + KAPPA * np.minimum(self.xq, l)
        z = float(np.sum(np.sin(th) @ self.zw))
        if base_exact and l < L and s > 0.0:
            # the exact slope has a kink at x = l inside element k: split it
            h = self.h
            zk = 0.0
            xi = np.concatenate((s * (ZX + 1) / 2, s + (1 - s) * (ZX + 1) / 2))
            wq = np.concatenate((ZW * s, ZW * (1 - s))) * (h / 2)
            thd = (W[k] * (-6 * xi + 6 * xi * xi) / h + TH[k] * (1 - 4 * xi + 3 * xi * xi)
                   + W[k + 1] * (6 * xi - 6 * xi * xi) / h + TH[k + 1] * (-2 * xi + 3 * xi * xi))
            thk = thd + KAPPA * np.minimum((k + xi) * h, l)
            zk = float(np.sin(thk) @ wq)
            z += zk - float(np.sum(np.sin(th[k]) * self.zw))
        return z, W[-1]


def crossing(ts, zs, level):
    """Crossing of level between ts[-2] and ts[-1] on the quadratic through the
    last three points (linear if fewer)."""
    if len(ts) < 3:
        t0, t1 = ts[-2], ts[-1]
        z0, z1 = zs[-2], zs[-1]
        return t0 + (level - z0) * (t1 - t0) / (z1 - z0)
    c = np.polyfit(np.array(ts[-3:]) - ts[-1], np.array(zs[-3:]) - level, 2)
    g = lambda t: np.polyval(c, t - ts[-1])
    try:
        return brentq(g, ts[-2], ts[-1], xtol=1e-15)
    except ValueError:
        t0, t1 = ts[-2], ts[-1]
        return t0 + (level - zs[-2]) * (t1 - t0) / (zs[-1] - zs[-2])


def simulate(psi_mm2, zeta=0.05, nel=40, spp=12800, spp_min=200, t_stop=None,
             want_max=True, extras=False, record=False, load="projected", front="force"):
    """Dynamic run; returns a dict of actuation times and maxima.

    Step size dt(t) = min(T1/spp_min, (T1/spp) exp(zeta omega1 t / 2)): fine while
    the higher modes excited at the start (they all decay as exp(-zeta omega1 t)
    under mass-proportional damping) are alive, coarser later; the accumulated
    phase error of mode n times its amplitude is then bounded by its value at
    constant dt = T1/spp at t = 1/(zeta omega1).
    extras: also track the uncorrected FE travel and the u - K^-1 f variant.
    load: "consistent" = f = int EI kappa_h N'' (plain Galerkin);
          "projected"  = f = K(t) Pi(t), Pi = L2 projection of the exact
          quasi-static shape (see the module docstring)."""
    psi = psi_mm2 * 1e-6
    t_full = L * L / psi
    t_end = t_full + 40 * T1 if t_stop is None else t_stop
    beam = Beam(nel)
    beta, gamma = 0.25, 0.5
    c0 = 2 * zeta * OMEGA1
    n = beam.ndof
    u = np.zeros(n)
    v = np.zeros(n)
    a = np.zeros(n)
    res = {"psi_mm2_s": psi_mm2, "zeta": zeta, "nel": nel, "steps_per_T1": spp, "load": load,
           "front_element": front,
           "min_steps_per_T1": spp_min, "t_end_s": t_end}
    names = ("z", "w", "zsub", "zraw", "wraw") if extras else ("z", "w")
    hist = {k: ([0.0], [0.0]) for k in names}
    tact = {k: None for k in names}
    zmax = {k: (0.0, 0.0) for k in names}
    rec = [] if record else None
    const = {}
    t = 0.0
    nstep = 0
    while t < t_end * (1 - 1e-12):
        dt = min(T1 / spp_min, T1 / spp * math.exp(zeta * OMEGA1 * t / 2))
        dt = min(dt, t_end - t) if t_end - t > 1e-9 * dt else dt
        t = t + dt
        nstep += 1
        l = min(math.sqrt(psi * t), L)
        if l >= L and "full" in const:
            K, M, f = const["full"]
            k, s = nel, 1.0
        else:
            K, M, f, k, s = beam.assemble(l, front)
            if load == "projected":
                f = beam.matvec(K, beam.projected_qs(l))
            if l >= L:
                const["full"] = (K, M, f)
        S = (1 + gamma * dt * c0) * M + beta * dt * dt * K
        us = u + dt * v + dt * dt * (0.5 - beta) * a
        vs = v + dt * (1 - gamma) * a
        rhs = f - c0 * beam.matvec(M, vs) - beam.matvec(K, us)
        a = solve_spd_banded(S, rhs)
        u = us + beta * dt * dt * a
        v = vs + gamma * dt * a
        z, wtip = beam.recover_fast(a, v, c0, l)
        vals = {"z": z, "w": wtip}
        if extras:
            u_s = solve_spd_banded(K, f)
            vals["zsub"], _ = beam.travel(u - u_s, l, k, s, True)
            vals["zraw"], vals["wraw"] = beam.travel(u, l, k, s, False)
        if record:
            rec.append((t, z, wtip) + ((vals["zsub"], vals["zraw"]) if extras else ()))
        for key in names:
            val = vals[key]
            ts, zs = hist[key]
            ts.append(t)
            zs.append(val)
            if len(ts) > 3:
                del ts[0], zs[0]
            if tact[key] is None and val >= GAP:
                tact[key] = crossing(ts, zs, GAP)
            if val > zmax[key][0]:
                zmax[key] = (val, t)
        if not want_max and all(tact[key] is not None for key in names):
            break
    res.update({
        "steps": nstep,
        "t_act_s": tact["z"], "t_act_small_rotation_s": tact["w"],
        "z_max_mm": zmax["z"][0] * 1e3 if want_max else None,
        "t_at_z_max_s": zmax["z"][1] if want_max else None,
        "w_max_mm": zmax["w"][0] * 1e3 if want_max else None,
    })
    if extras:
        res.update({"t_act_uncorrected_fe_s": tact["zraw"],
                    "t_act_qs_subtracted_s": tact["zsub"],
                    "t_act_small_rotation_uncorrected_fe_s": tact["wraw"]})
    if record:
        res["record"] = np.array(rec)
    return res


def static_fe_check(nel, ls):
    """m = c = 0: plain Galerkin FE (Hermite stiffness, consistent curvature load,
    travel from the FE slope w_h') vs. the arc formula, and the same with the
    flexibility-based front element."""
    beam = Beam(nel)
    out = []
    for l in ls:
        K, M, f, k, s = beam.assemble(l, "hermite")
        us = solveh_banded(K, f)
        zraw, _ = beam.travel(us, l, k, s, False)
        out.append({"l_mm": l * 1e3, "z_exact_mm": z_qs(l) * 1e3,
                    "z_fe_uncorrected_mm": zraw * 1e3})
    return out
    return out


# ----------------------------------------------------------------- driver
PSIS = [8.344, 20, 50, 90, 100, 200, 500, 2000]


def bmac_probe(exe, cases):
    """Run the bmac binary (fidelity = full, grade whatman-41) on each case; design
    files are written to a fresh directory under /tmp."""
    import subprocess
    import tempfile
    d = tempfile.mkdtemp(prefix="bmac_ref_probe_", dir="/tmp")
    base = os.path.join(d, "base.toml")
    subprocess.run([exe, "init", base], check=True, capture_output=True)
    tmpl = open(base).read()
    rows = []
    for c in cases:
        for mode in ("dynamic", "quasi-static"):
            if mode == "quasi-static" and c["zeta"] != 0.05:
                continue
            txt = tmpl
            txt = txt.replace("# washburn_mm2_per_s = 8.344", "washburn_mm2_per_s = %r #" % c["psi_mm2_s"])
            txt = txt.replace('fidelity = "auto"', 'fidelity = "full"')
            txt = txt.replace('# beam_mode = "auto"', 'beam_mode = "%s" #' % mode)
            txt = txt.replace("# damping_ratio = 0.05", "damping_ratio = %r #" % c["zeta"])
            f = os.path.join(d, "psi%g_%s_z%g.toml" % (c["psi_mm2_s"], mode, c["zeta"]))
            open(f, "w").write(txt)
            p = subprocess.run([exe, "run", f, "--format", "json"], capture_output=True, text=True)
            j = json.loads(p.stdout)
            ref_t = c["t_act_s"] if mode == "dynamic" else c["t_act_qs_s"]
            ref_z = c["z_max_mm"] if mode == "dynamic" else c["z_qs_max_mm"]
            rows.append({"psi_mm2_s": c["psi_mm2_s"], "zeta": c["zeta"], "mode": mode,
                         "bmac_actuation_time_s": j.get("actuation_time_s"),
                         "bmac_tip_travel_max_mm": j.get("tip_travel_max_mm"),
                         "bmac_full_wet_time_s": j.get("full_wet_time_s"),
                         "bmac_beam_model": j.get("beam_model"),
                         "ref_actuation_time_s": ref_t, "ref_tip_travel_max_mm": ref_z,
                         "ref_t_act_uncertainty_rel": c.get("t_act_uncertainty_rel"),
                         "rel_diff_t_act": j["actuation_time_s"] / ref_t - 1,
                         "rel_diff_z_max": j["tip_travel_max_mm"] / ref_z - 1})
    return {"bmac": exe, "design_dir": d, "rows": rows}


def fit_rule(cases, verbose=False):
    """e = |t_dyn - t_qs|/t_dyn against r = T1/t_dyn, e ~ C r^p (least squares in
    log-log) over the zeta = 0.05 cases with 1e-6 < e < 0.5 (as specified), and,
    because e(r) is not monotone at large r (psi = 2000 crosses near t_qs after an
    overshoot), also over the cases with r < 1 only and with r < 0.2 only."""
    out = {}
    for key, rmax in (("all", None), ("r_below_1", 1.0), ("r_below_0.2", 0.2)):
        pts = [(T1 / c["t_act_s"], c["rel_diff"], c["psi_mm2_s"]) for c in cases
               if c["zeta"] == 0.05 and 1e-6 < c["rel_diff"] < 0.5
               and (rmax is None or T1 / c["t_act_s"] < rmax)]
        if len(pts) < 2:
            continue
        x = np.log([p[0] for p in pts])
        y = np.log([p[1] for p in pts])
        p, lnC = np.polyfit(x, y, 1)
        C = math.exp(lnC)
        r3 = (1e-3 / C) ** (1 / p)
        out[key] = {"C": C, "p": p, "r_at_e_1e-3": r3, "t_act_over_T1_at_e_1e-3": 1 / r3,
                    "points_r_e_psi": pts, "residuals_log": [float(v) for v in y - (lnC + p * x)]}
        if verbose:
            print("fit e = C r^p (r = T1/t_dyn, zeta = 0.05, %s, %d points: psi %s): C = %.4g, "
                  "p = %.4f; e = 1e-3 at r = %.4g (t_act = %.1f T1); max |log resid| = %.2f"
                  % (key, len(pts), ",".join("%g" % q[2] for q in pts), C, p, r3, 1 / r3,
                     max(abs(v) for v in out[key]["residuals_log"])))
    return out


def main():
    quick = "--quick" in sys.argv
    here = os.path.dirname(os.path.abspath(__file__))
    NEL, SPP, SPP_CHECK = (20, 1600, 800) if quick else (40, 12800, 6400)
    t0 = time.time()
    print("kappa_h = %.6f 1/m   R = %.6f mm" % (KAPPA, 1e3 / KAPPA))
    print("EI_wet = %.6e N m^2  EI_dry = %.6e N m^2  (ratio %.4f)" % (EI_WET, EI_DRY, EI_DRY / EI_WET))
    print("m_wet = %.6e kg/m  m_dry = %.6e kg/m" % (M_WET, M_DRY))
    print("f1_wet = %.6f Hz  f1_dry = %.6f Hz  ratio dry/wet = %.6f  T1 = %.6e s"
          % (OMEGA1 / 2 / math.pi, OMEGA1_DRY / 2 / math.pi, OMEGA1_DRY / OMEGA1, T1))
    print("quasi-static: l_act = %.6f mm, max travel z_qs(L) = %.6f mm"
          % (L_ACT * 1e3, ZQS_MAX * 1e3))

    out = {"parameters": {
        "L_m": L, "width_m": WIDTH, "h_paper_m": H_P, "E_dry_Pa": E_DRY, "E_wet_Pa": E_WET,
        "eps_max": EPS, "basis_weight_kg_m2": BASIS, "porosity": POROSITY,
        "h_tape_m": H_T, "E_tape_Pa": E_T, "rho_tape": RHO_T, "rho_water": RHO_W, "gap_m": GAP},
        "derived": {"kappa_h_1_m": KAPPA, "EI_wet_Nm2": EI_WET, "EI_dry_Nm2": EI_DRY,
                    "m_wet_kg_m": M_WET, "m_dry_kg_m": M_DRY,
                    "f1_wet_Hz": OMEGA1 / 2 / math.pi, "f1_dry_Hz": OMEGA1_DRY / 2 / math.pi,
                    "omega1_wet_rad_s": OMEGA1, "T1_s": T1,
                    "dry_to_wet_frequency_ratio": OMEGA1_DRY / OMEGA1,
                    "l_act_qs_m": L_ACT, "z_qs_max_mm": ZQS_MAX * 1e3,
                    "l_act_qs_small_rotation_m": L_ACT_SMALL,
                    "w_qs_small_rotation_max_mm": w_qs_small(L) * 1e3},
        "settings": {"nel": NEL, "steps_per_T1_initial": SPP, "min_steps_per_T1": 200,
                     "check_run_steps_per_T1_initial": SPP_CHECK,
                     "integrator": "Newmark average acceleration, dt(t) = min(T1/200, "
                                   "T1/spp exp(zeta omega1 t/2))",
                     "mass": "consistent", "front_element": "flexibility-based stiffness",
                     "load": "K(t) Pi(t), Pi = L2 projection of the exact quasi-static shape",
                     "travel": "exact centreline from kappa = kappa_h + M/EI, M from equilibrium"}}

    # static check of the plain FE spatial discretisation
    ls = [0.5e-3, 1.3e-3, L_ACT, 7.77e-3, 12.1e-3, L]
    out["static_check"] = {str(n): static_fe_check(n, ls) for n in (20, 80, 320)}
    print("\nplain FE, static (m = c = 0), front inside an element: z [mm]")
    print("  %9s %11s %11s %11s %11s" % ("l [mm]", "exact", "nel=20", "nel=80", "nel=320"))
    for j, l in enumerate(ls):
        print("  %9.4f %11.7f %11.7f %11.7f %11.7f" % (
            l * 1e3, z_qs(l) * 1e3, *[out["static_check"][str(n)][j]["z_fe_uncorrected_mm"]
                                      for n in (20, 80, 320)]))

    # refinement (actuation time only)
    conv = []
    if quick:
        plan = [(200, 20, 800), (200, 20, 1600)]
    else:
        plan = ([(200, n, p) for n, p in ((20, 3200), (40, 3200), (20, 6400), (40, 6400),
                                          (80, 6400), (20, 12800), (40, 12800), (40, 25600))]
                + [(2000, n, p) for n, p in ((40, 3200), (40, 6400), (20, 12800), (40, 12800),
                                             (40, 25600), (40, 51200))]
                + [(20, 40, p) for p in (1600, 3200, 6400, 12800)])
    print("\nrefinement (actuation only; zeta = 0.05):")
    print("%8s %5s %6s %14s %14s" % ("psi", "nel", "spp", "t_act [s]", "t_act small-rot"))
    for psi, nel, spp in plan:
        r = simulate(psi, 0.05, nel, spp, t_stop=2 * t_qs(psi * 1e-6) + 3 * T1, want_max=False)
        conv.append(r)
        print("%8g %5d %6d %14.9f %14.9f" % (psi, nel, spp, r["t_act_s"],
                                           r["t_act_small_rotation_s"]))
        sys.stdout.flush()
    if not quick:
        for load, front in (("consistent", "hermite"), ("consistent", "force")):
            r = simulate(200, 0.05, 40, 6400, t_stop=0.1, want_max=False, load=load, front=front)
            conv.append(r)
            print("   psi 200, nel 40, spp 6400, plain Galerkin load, %s front element: "
                  "t_act = %.9f" % (front, r["t_act_s"]))
    out["refinement"] = conv

    cases = []
    print("\nmain cases (nel = %d, %d steps per T1 initially; check run at %d):"
          % (NEL, SPP, SPP_CHECK))
    print("%8s %5s %11s %10s %11s %10s %8s %8s %10s %10s" % (
        "psi", "zeta", "t_dyn [s]", "+-rel", "t_qs [s]", "rel diff", "t_dyn/T1", "r=T1/t",
        "zmax dyn", "t_dyn(w)"))
    runs = [(p, 0.05) for p in PSIS] + [(p, z) for p in (200, 50) for z in (0.01, 0.2)]
    for psi, zeta in runs:
        r = simulate(psi, zeta, NEL, SPP)
        chk = simulate(psi, zeta, NEL, SPP_CHECK, t_stop=r["t_act_s"] + 3 * T1, want_max=False)
        tq = t_qs(psi * 1e-6)
        r["t_act_check_s"] = chk["t_act_s"]
        r["t_act_uncertainty_rel"] = abs(chk["t_act_s"] / r["t_act_s"] - 1)
        r["t_act_qs_s"] = tq
        r["t_act_qs_small_rotation_s"] = L_ACT_SMALL ** 2 / (psi * 1e-6)
        r["rel_diff"] = abs(r["t_act_s"] - tq) / r["t_act_s"]
        r["rel_diff_signed_dyn_minus_qs_over_dyn"] = (r["t_act_s"] - tq) / r["t_act_s"]
        r["periods_to_actuation"] = r["t_act_s"] / T1
        r["r_T1_over_t_act"] = T1 / r["t_act_s"]
        r["z_qs_max_mm"] = ZQS_MAX * 1e3
        r["t_full_s"] = (L * L) / (psi * 1e-6)
        cases.append(r)
        print("%8g %5.2f %11.7f %10.1e %11.7f %10.3e %8.3f %8.4f %10.5f %10.7f" % (
            psi, zeta, r["t_act_s"], r["t_act_uncertainty_rel"], tq, r["rel_diff"],
            r["periods_to_actuation"], r["r_T1_over_t_act"], r["z_max_mm"],
            r["t_act_small_rotation_s"]))
        sys.stdout.flush()
    out["cases"] = cases

    out["fit"] = fit_rule(cases, verbose=True)
    if "--bmac" in sys.argv:
        exe = sys.argv[sys.argv.index("--bmac") + 1]
        pr = bmac_probe(exe, cases)
        out["bmac_probe"] = pr
        print("\nbmac probe (%s):" % exe)
        print("%8s %5s %13s %12s %12s %10s %10s %10s" % ("psi", "zeta", "mode", "bmac t_act",
                                                       "ref t_act", "rel", "bmac zmax", "rel"))
        for q in pr["rows"]:
            flag = " *" if abs(q["rel_diff_t_act"]) > 1e-3 or abs(q["rel_diff_z_max"]) > 1e-3 else ""
            print("%8g %5.2f %13s %12.7f %12.7f %10.2e %10.5f %10.2e%s" % (
                q["psi_mm2_s"], q["zeta"], q["mode"], q["bmac_actuation_time_s"],
                q["ref_actuation_time_s"], q["rel_diff_t_act"], q["bmac_tip_travel_max_mm"],
                q["rel_diff_z_max"], flag))
    name = "dynamic_beam_quick.json" if quick else "dynamic_beam.json"
    with open(os.path.join(here, name), "w") as fh:
        json.dump(out, fh, indent=1, default=float)
    print("wrote %s  (%.0f s)" % (os.path.join(here, name), time.time() - t0))


if __name__ == "__main__":
    main()

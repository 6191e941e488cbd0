#!/usr/bin/env python3
"""Independent reference: DYNAMIC, geometrically exact (large rotation, inextensible)
cantilever strip driven by a moving wetting front, vs. the quasi-static elastica.

Written from the physics below (numpy + scipy), not from bmac's source.
SI units inside; the JSON gives mm, s as labelled.

Model
-----
Strip L = 20 mm, width w = 4 mm, clamped at s = 0, free at s = L (s = arc length).
Paper (Whatman 41) h_p = 220 um, E_dry = 286 MPa, E_wet = 20 MPa, basis weight
85 g/m^2, porosity phi = 0.75, hygro strain eps_max = 0.008 wet / 0 dry (exponent 1);
tape h_t = 58 um, E_t = 300 MPa, rho_t = 1440 kg/m^3; water rho_w = 998.2 kg/m^3.
Binary saturation: a = 1 behind a sharp front, 0 ahead.

  kappa_h = 6 de (1+m)^2 / (h [3(1+m)^2 + (1+mn)(m^2 + 1/(mn))])  on the wet part,
            0 on the dry part (layer 1 = wet paper, 2 = tape, m = h1/h2, n = E1/E2,
            h = h1 + h2, de = eps_max)                     -> 43.162 1/m
  EI      = w (D - S^2/A), A = sum E_i h_i, S = sum E_i (z1^2 - z0^2)/2,
            D = sum E_i (z1^3 - z0^3)/3  (bonded section, E_wet or E_dry for the paper)
  m       = w (basis + rho_t h_t + rho_w phi h_p a)
  front   : l(t) = min(sqrt(psi t), L) (Lucas-Washburn, no channel);
            clamp feed: wet on [0, l];  tip feed: wet on [L - l, L].

Inextensible Kirchhoff rod, no shear, no rotary inertia of the section:
  r(s,t) = int_0^s (cos th, sin th) ds',  th(0) = 0,   M = EI (th' - kappa_h),  M(L) = 0,
  (balance of forces and moments)  with the distributed force per length
  f = -m r_tt - c m r_t + m g e_g,   c = 2 zeta omega1,
  omega1 = 1.875104^2 sqrt(EI_wet/(m_wet L^4))  (fully wet uniform strip; c constant).
  The equation uses m r_tt as written: the absorbed water brings no momentum flux.
  gravity = "none": no weight in the bending plane; "toward-tape": e_g = +z
  (tape face down, level strip; z = toward the tape = the curl direction, so the
  weight adds to the curl).  Travel z_tip = z(L, t), measured from the flat,
  unloaded line (the clamp tangent), so with weight z_tip(0) is the dry sag.
  Initial state: at rest in static equilibrium (flat; or the sagged dry elastica).

Discretisation in space: a chain of K rigid links
-------------------------------------------------
Link i (i = 0..K-1) covers s in [i h, (i+1) h], h = L/K; its angle th_i (generalised
coordinate) stands for the link AVERAGE of the exact tangent angle.  Then, exactly,
  th_j - th_{j-1} = int hat_j(s) th'(s) ds,  hat_j = 1 - |s - s_j|/h  (node s_j = j h;
  joint 0 at the clamp has the half hat on [0, h], th_{-1} = 0),
and with th' = kappa_h + M/EI the joint j carries
  compliance  c_j = int hat_j / EI ds,   eigen-rotation  b_j = int hat_j kappa_h ds,
  joint moment M_j = (th_j - th_{j-1} - b_j) / c_j,
  U = sum_j c_j M_j^2 / 2, elastic generalised force Q_j = -M_j + M_{j+1} (M_K = 0).
(M_j = M(s_j) is exact for a moment linear across an interior hat.)  Both integrals
are evaluated EXACTLY with the front inside the hat, and the link masses and first
and second mass moments (mu0, mu1, mu2 about the link's start) exactly split at the
front, so every coefficient is continuous in l: b_j and c_j are C^1 (a kink only in
their second derivative), the masses C^0, all kinks at l = multiples of h.  (The
first version lumped each joint's flexibility over [(j-1/2)h, (j+1/2)h]; its link
angles are then samples, not averages, of a field with a moving kink, piecewise
linear in l, and the resulting impulse train at every node crossing made the
dynamic response converge irregularly.  The hat weights remove those impulses.)
For a uniform strip the chain is the finite-difference beam EI d4w/h4 with the
consistent linear-element mass (m/6)(1, 4, 1): its bulk dispersion error cancels at
O((kh)^2); the clamp's half hat leaves an O(h^2) error (mode 1: -0.46/K^2).
Unloaded, the static chain gives the exact link-average angles; its tip travel is
O((kappa h)^2) from the exact arcs (1.2e-6 at K = 160).
Kinematics are exact: r(s) = sum_{k<i} h e(th_k) + xi e(th_i) on link i, so
  M_jk = cos(th_j - th_k) G_max(j,k) (j != k),  M_jj = h^2 B_{j+1} + mu2_j,
  G_k = h (h B_{k+1} + mu1_k),  B_k = sum_{i>=k} mu0_i,
and the equations of motion (d'Alembert with m r_tt as written) are
  M(th) th_tt = Q_el + Q_g + C(th) th_t^2 - c M(th) th_t,
  C_jk = sin(th_k - th_j) G_max(j,k),   Q_g,j = g cos th_j (h B_{j+1} + mu1_j).
M v and C v are evaluated in O(K) through the semiseparable form of G_max(j,k)
(cumulative sums); M is assembled densely only for the Newton matrix.

Discretisation in time: Radau IIA (3 stages, order 5, L-stable), own implementation
-------------------------------------------------------------------------------------
The collocation equations are written in the implicit form M(th_i) (w'_i + c w_i) = Q_i
(no inverse of M at the stages); simplified Newton with the frozen matrix
  [[mu I, -I], [K_T, (mu + c) M_J]]  reduced to one real SPD and one complex K x K
system (mu(mu + c) M_J + K_T) x = ..., with Hairer's eigen-transformation of the
Radau matrix.  Error estimate: Hairer's embedded third-order formula filtered by the
real Newton matrix, measured in a "modal displacement" norm
  ||e||^2 = (e_th^T M e_th + (M e_w)^T K_T^{-1} (M e_w)) / m_total
(the RMS displacement error of the centreline, each mode's velocity error divided
by its own frequency), against the absolute tolerance tol x S, S = the smallest gap
not yet reached (the full quasi-static travel once all are reached, for the
maximum).  The norm weights each bending mode by its contribution to the travel,
so a higher mode is resolved while its amplitude matters at the tolerance and
damped (L-stability) once it does not.  Every front crossing of a node is a step
boundary (the coefficients' kinks), so the local order is never lost.  The
sqrt(t) start (front speed infinite at t = 0) is taken by the step-size control
from h0 = 1e-12 s.  Step-size control as in Hairer's RADAU5 (predictive, safety
factor), with the Newton matrices cached per step size.
Events: after each step the collocation polynomial is sampled (12 points); a
crossing of a gap or a local maximum of z_tip is then polished by re-stepping from
the step's start to the event (Newton on the time with z_t and z_tt of the state),
so events carry the accuracy of the steps, not of the dense output.
Actuation time for gap g = first time z_tip >= g; maximum travel = max of z_tip over
[0, t_full + 30 T1], t_full = L^2/psi, T1 = 2 pi/omega1.

Convergence (per case, in the JSON): every case is run four times,
  K = 80, 160, 320 at tol = 1e-5 (the K = 320 run is the one reported), and
  K = 160 at tol = 1e-6.
Spatial error of the K = 320 value from the three levels: d1 = q(160) - q(80),
d2 = q(320) - q(160), r = |d1/d2|; u_space = max(|d2|/3, |d2|/(r - 1)) when r > 1.25
(the geometric tail of the observed convergence, never less than K^-2 would give),
else 4 max(|d1|, |d2|) (not yet converging regularly).  Time-integration error:
u_time = |q(160, 1e-5) - q(160, 1e-6)|.  uncertainty_rel = (u_space + u_time)/|q|,
the larger of the actuation time's and the maximum travel's; both parts, the
per-run values and the observed ratio r are in each entry.
For the smooth part of the response the chain converges as K^-2 (r ~ 4).
Where the numbers are less accurate, and why: the sqrt(t) start excites every
bending mode n with a tip amplitude ~ n^-3 sqrt(psi) (the clamp feed's infinite front
speed at t = 0; the tip feed's start is a ramp with a similar n^-3 law), and
mass-proportional damping lets every mode ring down only as exp(-zeta omega1 t).
The travel is therefore a rough signal (ripple velocities ~ n^-1).  A first
crossing that happens early (small gaps, fast psi) or on a near-plateau of z_tip(t)
(the staircase left by the ringing first mode; actuation_time_condition =
g/(z_t t) in each entry measures it) depends on mode phases that a chain of K
links carries with errors ~ (n/K)^2 omega_n t.  Those entries converge more slowly
than K^-2 (r < 4), and their uncertainty_rel can exceed 1e-4; they are counted in
_checks.convergence.  An actuation just reached by an overshoot peak (a crossing
near a tangency) is the extreme case.

Quasi-static reference per case: no weight: the exact arcs
  clamp feed z(l) = (1 - cos kl)/k + (L - l) sin kl,  tip feed z(l) = (1 - cos kl)/k;
with weight: the exact inextensible elastica under the dead weight
  th' = kappa_h + M/EI, M' = -cos th V_z, V_z(s) = g int_s^L m, th(0) = 0, M(L) = 0,
shooting on M(0) (Newton with the variational equations, DOP853 at rtol 1e-13,
pieces split at the front); events in l, mapped to t = l^2/psi.

Self-checks (_checks): first frequencies of the uniform dry and wet chain vs
1.875104^2 sqrt(EI/(m L^4)); the quasi-static limit (psi = 0.1 mm^2/s, clamp feed,
3 mm gap, zeta = 0.05 and 0.2) vs the arc closed form; the dry sag of the chain vs
the continuum elastica (and a half-wet strip under its weight, both feeds); the
O(K) mass-matrix products vs the dense matrix, and the dense matrix vs the kinetic
energy of the exact kinematics by quadrature.

Usage: dynamic_strip.py [--quick] [--workers N] [--reuse]
  writes dynamic_strip.json (or /tmp/dynamic_strip_quick.json with --quick: K = 10/20/40,
  tol = 1e-4/1e-5, five cases).  --reuse picks up the runs an interrupted invocation
  cached in /tmp.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse
import json
import math
import pickle
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import eigh, solveh_banded
from scipy.linalg.lapack import dpotrf, dpotrs, zgetrf, zgetrs
from scipy.optimize import brentq, minimize_scalar

HERE = os.path.dirname(os.path.abspath(__file__))

# ----------------------------------------------------------------- parameters
L = 20e-3
WIDTH = 4e-3
H_P, E_DRY, E_WET, EPS = 220e-6, 286e6, 20e6, 0.008
BASIS, POROSITY = 0.085, 0.75
H_T, E_T, RHO_T = 58e-6, 300e6, 1440.0
RHO_W = 998.2
G = 9.80665
BL1 = 1.8751040687119611 ** 2      # first root of cos x cosh x = -1, squared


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
OMEGA1 = BL1 * math.sqrt(EI_WET / (M_WET * L ** 4))
OMEGA1_DRY = BL1 * math.sqrt(EI_DRY / (M_DRY * L ** 4))
T1 = 2 * math.pi / OMEGA1
TAIL_PERIODS = 30


def set_strip(length_m, width_m):
    """Set the strip's length and width (module globals; the paper, tape and water as
    above) and everything derived from them.  Without weight the width only scales EI and
    m together, so the dynamics do not depend on it; it is set all the same."""
    global L, WIDTH, EI_WET, EI_DRY, M_DRY, M_WET, OMEGA1, OMEGA1_DRY, T1
    L, WIDTH = length_m, width_m
    EI_WET = bending_stiffness(E_WET)
    EI_DRY = bending_stiffness(E_DRY)
    M_DRY = WIDTH * (BASIS + RHO_T * H_T)
    M_WET = WIDTH * (BASIS + RHO_T * H_T + RHO_W * POROSITY * H_P)
    OMEGA1 = BL1 * math.sqrt(EI_WET / (M_WET * L ** 4))
    OMEGA1_DRY = BL1 * math.sqrt(EI_DRY / (M_DRY * L ** 4))
    T1 = 2 * math.pi / OMEGA1


# ----------------------------------------------------------------- continuum statics
def z_arc(l, feed):
    """Exact unloaded tip travel with wetted length l."""
    k = KAPPA
    if feed == "clamp":
        return (1 - math.cos(k * l)) / k + (L - l) * math.sin(k * l)
    return (1 - math.cos(k * l)) / k


class Elastica:
    """Exact inextensible elastica under its dead weight (per length m g, +z),
    shooting on the clamp moment; pieces split at the front."""

    def __init__(self, feed, g=G, rtol=1e-13):
        self.feed = feed
        self.g = g
        self.rtol = rtol
        self.M0 = None

    def pieces(self, l):
        wet = (KAPPA, EI_WET, M_WET)
        dry = (0.0, EI_DRY, M_DRY)
        if self.feed == "clamp":
            segs = [(0.0, l, wet), (l, L, dry)]
        else:
            segs = [(0.0, L - l, dry), (L - l, L, wet)]
        segs = [sg for sg in segs if sg[1] - sg[0] > 0]
        # V_z at the end of each piece (resultant of the weight beyond)
        out = []
        V = 0.0
        for a, b, (k, EI, m) in reversed(segs):
            out.append((a, b, k, EI, m * self.g, V))
            V += m * self.g * (b - a)
        return list(reversed(out))

    def shoot(self, l, M0):
        y = np.array([0.0, M0, 0.0, 0.0, 0.0, 1.0])   # th, M, x, z, dth, dM
        for a, b, k, EI, q, Vb in self.pieces(l):
            def f(s, y, b=b, k=k, EI=EI, q=q, Vb=Vb):
                th, M, x, z, dth, dM = y
                c, sn = math.cos(th), math.sin(th)
                Vz = Vb + q * (b - s)
                return [k + M / EI, -c * Vz, c, sn, dM / EI, sn * Vz * dth]
            sol = solve_ivp(f, (a, b), y, method="DOP853", rtol=self.rtol,
                            atol=[1e-16, 1e-20, 1e-18, 1e-18, 1e-12, 1e-14])
            y = sol.y[:, -1]
        return y

    def solve(self, l):
        """(z_tip, x_tip, th_tip, M0) of the static elastica at wetted length l."""
        if self.M0 is None:
            # small-rotation guess: moment of the weight about the clamp
            self.M0 = self.g * (M_DRY * L * L / 2)
        M0 = self.M0
        for it in range(40):
            y = self.shoot(l, M0)
            step = y[1] / y[5]
            M0 -= step
            if abs(step) <= 1e-14 * abs(M0):
                break
        else:
            raise RuntimeError("elastica Newton did not converge")
        y = self.shoot(l, M0)
        self.M0 = M0
        return y[3], y[2], y[0], M0


class QuasiStatic:
    """Quasi-static travel as a function of the wetted length, and its events."""

    def __init__(self, feed, gravity):
        self.feed = feed
        self.gravity = gravity
        self.el = Elastica(feed) if gravity == "toward-tape" else None

    def z(self, l):
        if self.el is None:
            return z_arc(l, self.feed)
        return self.el.solve(l)[0]

    def first_crossing(self, gap, n=41):
        ls = np.linspace(0.0, L, n)
        zp = self.z(0.0)
        if zp >= gap:
            return 0.0
        for a, b in zip(ls[:-1], ls[1:]):
            zb = self.z(b)
            if zb >= gap:
                return brentq(lambda x: self.z(x) - gap, a, b, xtol=1e-17, rtol=1e-15)
        return None

    def maximum(self, n=41):
        ls = np.linspace(0.0, L, n)
        zs = np.array([self.z(x) for x in ls])
        i = int(np.argmax(zs))
        if i == n - 1:
            return float(zs[i]), L
        a, b = ls[max(i - 1, 0)], ls[min(i + 1, n - 1)]
        r = minimize_scalar(lambda x: -self.z(x), bounds=(a, b), method="bounded",
                            options=dict(xatol=1e-12))
        return float(-r.fun), float(r.x)


# ----------------------------------------------------------------- the chain
class Chain:
    def __init__(self, K, feed="clamp", gravity="none", zeta=0.05):
        self.K = K
        self.h = h = L / K
        j = np.arange(K)
        self.s0 = j * h
        self.ulo = np.where(j == 0, 0.0, -1.0)     # joint 0: half hat (theta' = 0 for s < 0)
        self.hat = np.where(j == 0, h / 2, h)      # int of the hat over the strip
        self.feed = feed
        self.g = G if gravity == "toward-tape" else 0.0
        self.c = 2 * zeta * OMEGA1
        self.idxmax = np.maximum.outer(j, j)
        self.diag = np.diag_indices(K)

    def props(self, l):
        """Front-dependent coefficients for an array of wetted lengths l -> (n, K)."""
        h = self.h
        l = np.atleast_1d(np.asarray(l, dtype=float))[:, None]
        if self.feed == "clamp":
            lo, hi = np.zeros_like(l), l
        else:
            lo, hi = L - l, np.full_like(l, L)
        # joint j: hat weight 1 - |s - s_j|/h on [s_j - h, s_j + h] (clipped to s >= 0)
        u0 = np.clip((lo - self.s0) / h, self.ulo, 1.0)
        u1 = np.clip((hi - self.s0) / h, self.ulo, 1.0)
        F = lambda u: u - u * np.abs(u) / 2
        wl = h * (F(u1) - F(u0))                     # int hat over the wet part
        comp = (self.hat - wl) / EI_DRY + wl / EI_WET
        x0 = np.clip(lo - self.s0, 0.0, h)
        x1 = np.clip(hi - self.s0, 0.0, h)
        dm = M_WET - M_DRY
        mu0 = M_DRY * h + dm * (x1 - x0)
        mu1 = M_DRY * h * h / 2 + dm * (x1 ** 2 - x0 ** 2) / 2
        mu2 = M_DRY * h ** 3 / 3 + dm * (x1 ** 3 - x0 ** 3) / 3
        B = np.cumsum(mu0[:, ::-1], axis=1)[:, ::-1]
        Bn = np.zeros_like(B)
        Bn[:, :-1] = B[:, 1:]
        gq = h * Bn + mu1
        Gk = h * gq
        return dict(k=1.0 / comp, beta=KAPPA * wl, gq=gq, G=Gk,
                    dW=h * h * Bn + mu2 - Gk, mtot=B[:, 0].copy())

    # --- O(K) products with the semiseparable kernel G_max(j,k)
    @staticmethod
    def _what(Gk, v):
        gv = Gk * v
        rc = np.cumsum(gv[..., ::-1], axis=-1)[..., ::-1] - gv
        return Gk * np.cumsum(v, axis=-1) + rc

    def Mv(self, P, th, v, cs=None, sn=None):
        if cs is None:
            cs, sn = np.cos(th), np.sin(th)
        Gk = P["G"]
        return cs * self._what(Gk, cs * v) + sn * self._what(Gk, sn * v) + P["dW"] * v

    def forces(self, P, th, om, cs=None, sn=None):
        """Q_el + Q_g + centrifugal C(th) om^2."""
        if cs is None:
            cs, sn = np.cos(th), np.sin(th)
        d = th.copy()
        d[..., 1:] -= th[..., :-1]
        Mj = (d - P["beta"]) * P["k"]
        Q = -Mj
        Q[..., :-1] += Mj[..., 1:]
        if self.g:
            Q += self.g * cs * P["gq"]
        w2 = om * om
        Gk = P["G"]
        Q += cs * self._what(Gk, sn * w2) - sn * self._what(Gk, cs * w2)
        return Q

    def mass_dense(self, P, th):
        cs, sn = np.cos(th), np.sin(th)
        Mm = (np.outer(cs, cs) + np.outer(sn, sn)) * P["G"][0][self.idxmax]
        Mm[self.diag] += P["dW"][0]
        return Mm

    def KT(self, P, th):
        k = P["k"][0]
        K = self.K
        A = np.zeros((K, K))
        d = k.copy()
        d[:-1] += k[1:]
        if self.g:
            d += self.g * np.sin(th) * P["gq"][0]
        A[self.diag] = d
        i = np.arange(K - 1)
        A[i, i + 1] = -k[1:]
        A[i + 1, i] = -k[1:]
        return A

    def accel(self, P, th, om):
        """Exact accelerations (single state): M^-1 (Q) - c om."""
        Mm = self.mass_dense(P, th)
        rhs = self.forces(P, th[None, :], om[None, :])[0]
        c, info = dpotrf(Mm, lower=0, clean=0)
        if info:
            raise RuntimeError("mass matrix not SPD")
        x, info = dpotrs(c, rhs, lower=0)
        return x - self.c * om

    def ztip(self, th):
        return self.h * np.sum(np.sin(th), axis=-1)

    def zdot(self, th, om):
        return self.h * np.sum(np.cos(th) * om, axis=-1)

    def zddot(self, th, om, al):
        return self.h * np.sum(np.cos(th) * al - np.sin(th) * om * om, axis=-1)

    def static(self, l=0.0, th0=None):
        P = self.props(l)
        th = np.zeros(self.K) if th0 is None else th0.copy()
        for it in range(60):
            Q = self.forces(P, th[None, :], np.zeros((1, self.K)))[0]
            dth = np.linalg.solve(self.KT(P, th), Q)
            th += dth
            if np.max(np.abs(dth)) < 1e-16:
                break
        return th

    def frequencies(self, l, n=4):
        P = self.props(l)
        th = np.zeros(self.K)
        w2 = eigh(self.KT(P, th), self.mass_dense(P, th), eigvals_only=True)
        return np.sqrt(w2[:n])


# ----------------------------------------------------------------- Radau IIA (5)
S6 = 6 ** 0.5
RC = np.array([(4 - S6) / 10, (4 + S6) / 10, 1.0])
RE = np.array([-13 - 7 * S6, -13 + 7 * S6, -1]) / 3
MU_REAL = 3 + 3 ** (2 / 3) - 3 ** (1 / 3)
MU_COMPLEX = (3 + 0.5 * (3 ** (1 / 3) - 3 ** (2 / 3)) - 0.5j * (3 ** (5 / 6) + 3 ** (7 / 6)))
RT = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1, 1, 0]])
RTI = np.linalg.inv(RT)
RA = np.array([[(88 - 7 * S6) / 360, (296 - 169 * S6) / 1800, (-2 + 3 * S6) / 225],
               [(296 + 169 * S6) / 1800, (88 + 7 * S6) / 360, (-2 - 3 * S6) / 225],
               [(16 - S6) / 36, (16 + S6) / 36, 1 / 9]])
RAI = np.linalg.inv(RA)
RP = np.array([
    [13 / 3 + 7 * S6 / 3, -23 / 3 - 22 * S6 / 3, 10 / 3 + 5 * S6],
    [13 / 3 - 7 * S6 / 3, -23 / 3 + 22 * S6 / 3, 10 / 3 - 5 * S6],
    [1 / 3, -8 / 3, 10 / 3]])
NEWTON_MAXITER = 10


class Integrator:
    """Radau IIA for M(th) th'' = Q(th, th', t), state y = (th, w)."""

    def __init__(self, ch, lfun, tol, newton_tol=1e-3, hmax=np.inf):
        self.ch = ch
        self.K = ch.K
        self.lfun = lfun
        self.tol = tol
        self.ntol = newton_tol
        self.hmax = hmax
        self.stats = dict(steps=0, rejected=0, newton_iters=0, jacobians=0, factorizations=0,
                          event_restarts=0)

    # ---- linear algebra of the frozen Newton matrix
    def jacobian(self, t, y):
        self.stats["jacobians"] += 1
        ch = self.ch
        P = ch.props(self.lfun(t))
        th = y[:self.K]
        self.MJ = ch.mass_dense(P, th)
        self.KJ = ch.KT(P, th)
        ab = np.zeros((2, self.K))           # K_T is tridiagonal: banded solve, O(K^2)
        ab[1] = np.diag(self.KJ)
        ab[0, 1:] = np.diag(self.KJ, 1)
        X = solveh_banded(ab, self.MJ, check_finite=False)
        self.NW = self.MJ @ X
        self.mtot = float(P["mtot"][0])
        self.lu_cache = {}

    REUSE = 0.2

    def factor(self, h):
        """Factorise the two Newton matrices for step h (cached per Jacobian).  A cached
        factorisation for a step within 20 % of h is reused: the simplified Newton
        iteration then converges a little more slowly, to the same solution."""
        best = None
        for hc in self.lu_cache:
            d = abs(hc / h - 1)
            if d <= self.REUSE and (best is None or d < best[0]):
                best = (d, hc)
        if best is not None:
            hc = best[1]
            self.LUr, self.LUc, self.piv = self.lu_cache[hc]
            self.mr_f, self.mc_f = MU_REAL / hc, MU_COMPLEX / hc
            return
        self.stats["factorizations"] += 1
        c = self.ch.c
        mr = MU_REAL / h
        mc = MU_COMPLEX / h
        self.LUr, info = dpotrf(mr * (mr + c) * self.MJ + self.KJ, lower=0, clean=0)
        if info:
            raise RuntimeError("real Newton matrix not SPD")
        self.LUc, self.piv, info = zgetrf(mc * (mc + c) * self.MJ + self.KJ)
        if len(self.lu_cache) >= 4:
            self.lu_cache.pop(next(iter(self.lu_cache)))
        self.lu_cache[h] = (self.LUr, self.LUc, self.piv)
        self.mr_f, self.mc_f = mr, mc

    def solve_real(self, rt, rw_m, mu=None):
        """(mu I - J)^-1 applied to (rt, rw) with rw_m = M_J rw given (mu of the
        factorised matrix)."""
        mu = self.mr_f
        xt, info = dpotrs(self.LUr, rw_m + (mu + self.ch.c) * (self.MJ @ rt), lower=0)
        return xt, mu * xt - rt

    def solve_complex(self, rt, rw_m, mu=None):
        mu = self.mc_f
        xt, info = zgetrs(self.LUc, self.piv, rw_m + (mu + self.ch.c) * (self.MJ @ rt))
        return xt, mu * xt - rt

    def norm(self, et, ew):
        v = et @ (self.MJ @ et) + ew @ (self.NW @ ew)
        return math.sqrt(max(v, 0.0) / self.mtot) / self.tol

    # ---- one collocation solve
    def newton(self, t, y, h, Z0):
        K = self.K
        ch = self.ch
        c = ch.c
        mr = MU_REAL / h
        mc = MU_COMPLEX / h
        P = ch.props([self.lfun(t + RC[i] * h) for i in range(3)])
        y_th, y_om = y[:K], y[K:]
        W = RTI @ Z0
        Z = Z0
        old = None
        rate = None
        for k in range(NEWTON_MAXITER):
            self.stats["newton_iters"] += 1
            D = RAI @ Z / h
            th = y_th + Z[:, :K]
            om = y_om + Z[:, K:]
            cs, sn = np.cos(th), np.sin(th)
            rt = om - D[:, :K]
            rw = ch.forces(P, th, om, cs, sn) - ch.Mv(P, th, D[:, K:] + c * om, cs, sn)
            Rt = RTI @ rt
            Rw = RTI @ rw
            xr_t, xr_w = self.solve_real(Rt[0], Rw[0], mr)
            xc_t, xc_w = self.solve_complex(Rt[1] + 1j * Rt[2], Rw[1] + 1j * Rw[2], mc)
            try:
                dn = math.sqrt((self.norm(xr_t, xr_w) ** 2 + self.norm(xc_t.real, xc_w.real) ** 2
                                + self.norm(xc_t.imag, xc_w.imag) ** 2) / 3)
            except OverflowError:
                return False, k + 1, Z, rate
            if not math.isfinite(dn):
                return False, k + 1, Z, rate
            if old is not None:
                rate = dn / old
                if rate >= 1 or rate ** (NEWTON_MAXITER - k) / (1 - rate) * dn > self.ntol:
                    return False, k + 1, Z, rate
            W[0, :K] += xr_t
            W[0, K:] += xr_w
            W[1, :K] += xc_t.real
            W[1, K:] += xc_w.real
            W[2, :K] += xc_t.imag
            W[2, K:] += xc_w.imag
            Z = RT @ W
            if dn == 0 or (rate is not None and rate / (1 - rate) * dn < self.ntol) \
                    or dn < 1e-2 * self.ntol:
                return True, k + 1, Z, rate
            old = dn
        return False, NEWTON_MAXITER, Z, rate

    def mres(self, t, y):
        """M(th) w' of the exact equations at (t, y): Q(th, w) - c M(th) w (O(K))."""
        K = self.K
        ch = self.ch
        P = ch.props(self.lfun(t))
        th, om = y[None, :K], y[None, K:]
        return (ch.forces(P, th, om) - ch.c * ch.Mv(P, th, om))[0]

    def f_exact(self, t, y):
        K = self.K
        P = self.ch.props(self.lfun(t))
        return np.concatenate((y[K:], self.ch.accel(P, y[:K], y[K:])))

    def substep(self, t, y, h, poly=None, depth=0):
        """Integrate from (t, y) over exactly h with converged Radau steps (for events).
        poly = (Q, H): the step's collocation polynomial y(t + x H) = y + Q [x, x^2, x^3],
        used as the Newton guess.  Splits the interval if Newton fails."""
        self.stats["event_restarts"] += 1

        def guess(t0, y0, hs):
            if poly is None:
                return np.zeros((3, y.size))
            Q, H = poly
            x = (t0 + RC * hs - t) / H
            return (Q @ np.vstack((x, x ** 2, x ** 3))).T + (y - y0)

        for attempt in range(2):
            self.factor(h)
            conv, nit, Z, rate = self.newton(t, y, h, guess(t, y, h))
            if conv:
                return y + Z[-1]
            self.jacobian(t, y)
        if depth > 8:
            raise RuntimeError("event sub-step did not converge")
        y1 = self.substep(t, y, h / 2, poly, depth + 1)
        # the second half: shift the polynomial's origin is not needed (guess uses t)
        return self._sub2(t, y, h, y1, poly, depth)

    def _sub2(self, t, y, h, y1, poly, depth):
        tm = t + h / 2
        if poly is None:
            return self.substep(tm, y1, h / 2, None, depth + 1)
        Q, H = poly
        # re-express the polynomial about tm: y(t + x H) - y1 evaluated at the new stages
        for attempt in range(2):
            self.factor(h / 2)
            x = (tm + RC * h / 2 - t) / H
            Z0 = (Q @ np.vstack((x, x ** 2, x ** 3))).T + (y - y1)
            conv, nit, Z, rate = self.newton(tm, y1, h / 2, Z0)
            if conv:
                return y1 + Z[-1]
            self.jacobian(tm, y1)
        return self.substep(tm, y1, h / 2, None, depth + 1)

    # ---- main loop
    def run(self, y0, t0, t_end, breakpoints, events, h0=1e-12, stop=None):
        t = t0
        y = y0.copy()
        K = self.K
        self.jacobian(t, y)
        cur_jac = True
        r0 = self.mres(t, y)
        h = h0
        Q = None
        bp = []
        for b in sorted(b for b in breakpoints if t0 < b < t_end):
            if not bp or b - bp[-1] > 1e-12 * b:
                bp.append(b)
        if bp and t_end - bp[-1] <= 1e-12 * t_end:
            bp.pop()
        bp.append(t_end)
        ib = 0
        err_old = h_old = None
        while t < t_end:
            while ib < len(bp) - 1 and bp[ib] <= t * (1 + 1e-13):
                ib += 1
            hh = min(h, self.hmax)
            h_prop = hh
            clipped = False
            if t + 1.05 * hh >= bp[ib]:
                hh = bp[ib] - t
                clipped = hh < h_prop
            rejected = False
            while True:
                if Q is not None:
                    x = (t + RC * hh - told) / hlast
                    Z0 = (Q @ np.vstack((x, x ** 2, x ** 3))).T + (yold - y)
                else:
                    Z0 = np.zeros((3, y.size))
                self.factor(hh)
                conv, nit, Z, rate = self.newton(t, y, hh, Z0)
                if not conv:
                    if not cur_jac:
                        self.jacobian(t, y)
                        cur_jac = True
                        continue
                    hh *= 0.5
                    self.stats["rejected"] += 1
                    rejected = True
                    continue
                ZE = Z.T @ RE / hh
                mr = MU_REAL / hh
                et, ew = self.solve_real(y[K:] + ZE[:K], r0 + self.MJ @ ZE[K:], mr)
                en = self.norm(et, ew)
                if rejected and en > 1:
                    y1 = y + np.concatenate((et, ew))
                    et, ew = self.solve_real(y1[K:] + ZE[:K], self.mres(t, y1) + self.MJ @ ZE[K:], mr)
                    en = self.norm(et, ew)
                safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + nit)
                if en > 1:
                    mult = 1.0 if (err_old is None or h_old is None) else \
                        hh / h_old * (err_old / en) ** 0.25
                    hh *= max(0.2, safety * min(1.0, mult) * en ** -0.25)
                    self.stats["rejected"] += 1
                    rejected = True
                    continue
                break
            self.stats["steps"] += 1
            ynew = y + Z[-1]
            tnew = t + hh
            if en == 0:
                fac = 10.0
            else:
                mult = 1.0 if (err_old is None or h_old is None) else \
                    hh / h_old * (err_old / en) ** 0.25
                fac = min(10.0, safety * min(1.0, mult) * en ** -0.25)
            Q = Z.T @ RP
            yold, told, hlast = y, t, hh
            h_old, err_old = hh, en
            events(self, t, y, tnew, ynew, Q, hh)
            recompute = (nit > 3 and rate is not None and rate > 0.05) or nit >= 6
            if 0.9 <= fac < 1.3:
                h = hh
            else:
                h = hh * fac
            if clipped and not rejected:
                h = max(h, h_prop) if fac >= 1.0 else min(h, h_prop)
            t, y = tnew, ynew
            if stop is not None and stop():
                break
            r0 = self.mres(t, y)
            if recompute:
                self.jacobian(t, y)
                cur_jac = True
            else:
                cur_jac = False
        return t, y


class Events:
    """First crossings of the gaps and the global maximum of z_tip."""

    NS = 12

    def __init__(self, ch, gaps, y0, t0=0.0, tol_rel=None):
        self.tol_rel = tol_rel
        self.ch = ch
        self.K = ch.K
        self.pending = sorted(gaps)
        self.found = {}
        self.zdot_at = {}
        z0 = float(ch.ztip(y0[:ch.K]))
        self.zmax, self.tmax, self.zmax_refined = z0, t0, True
        for g in list(self.pending):
            if z0 >= g:
                self.found[g] = t0
                self.pending.remove(g)
        self.xs = np.linspace(0.0, 1.0, self.NS + 1)[1:]

    def scale(self):
        """Size of the next quantity to be found: the smallest pending gap, or the
        full quasi-static travel once all gaps are found (for the maximum)."""
        return min(self.pending) if self.pending else z_arc(L, "clamp")

    def state_at(self, integ, t, y, t1, ynew, fnew, hh, tq, Q=None):
        if tq >= t1:
            return ynew, integ.f_exact(t1, ynew)
        if tq <= t:
            return y, integ.f_exact(t, y)
        yq = integ.substep(t, y, tq - t, None if Q is None else (Q, hh))
        return yq, integ.f_exact(tq, yq)

    def __call__(self, integ, t, y, tnew, ynew, Q, hh):
        fnew = None
        ch, K = self.ch, self.K
        xs = self.xs
        ys = y[:K][None, :] + (Q[:K] @ np.vstack((xs, xs ** 2, xs ** 3))).T
        zs = ch.ztip(ys)
        zs[-1] = ch.ztip(ynew[:K])
        z_start = ch.ztip(y[:K])
        poly_z = lambda x: float(ch.ztip(y[:K] + Q[:K] @ np.array([x, x * x, x ** 3])))
        # ---- gap crossings
        for g in list(self.pending):
            idx = np.nonzero(zs >= g)[0]
            if idx.size == 0:
                continue
            i = idx[0]
            xa = 0.0 if i == 0 else xs[i - 1]
            xb = xs[i]
            if i == self.NS - 1 and zs[-1] >= g and (i == 0 or zs[i - 1] < g):
                pass
            try:
                xg = brentq(lambda x: poly_z(x) - g, xa, xb, xtol=1e-15)
            except ValueError:
                xg = xb
            tg = t + xg * hh
            for it in range(8):
                yq, fq = self.state_at(integ, t, y, tnew, ynew, fnew, hh, tg, Q)
                F = float(ch.ztip(yq[:K])) - g
                dz = float(ch.zdot(yq[:K], yq[K:]))
                if dz <= 0:
                    break
                dt = -F / dz
                tg = min(max(tg + dt, t), tnew)
                if abs(dt) < 1e-13 * tg:
                    break
            self.found[g] = tg
            self.zdot_at[g] = dz
            self.pending.remove(g)
            if self.tol_rel is not None:
                integ.tol = self.tol_rel * self.scale()
        # ---- maximum
        zall = np.concatenate(([z_start], zs))
        i = int(np.argmax(zall))
        if zall[i] > self.zmax:
            if i == len(zall) - 1 and float(ch.zdot(ynew[:K], ynew[K:])) >= 0:
                self.zmax, self.tmax, self.zmax_refined = float(zall[i]), tnew, False
            elif i == 0 and float(ch.zdot(y[:K], y[K:])) <= 0:
                self.zmax, self.tmax, self.zmax_refined = float(zall[0]), t, False
            else:
                # interior maximum (the start is excluded: i == 0 with a rising start
                # means the peak lies in (0, xs[0]))
                xa = xs[i - 2] if i >= 2 else 0.0
                xb = xs[i] if i < len(xs) else 1.0
                r = minimize_scalar(lambda x: -poly_z(x), bounds=(xa, xb), method="bounded",
                                    options=dict(xatol=1e-12))
                tq = t + r.x * hh
                zq = -r.fun
                for it in range(8):
                    yq, fq = self.state_at(integ, t, y, tnew, ynew, fnew, hh, tq, Q)
                    zq = float(ch.ztip(yq[:K]))
                    zd = float(ch.zdot(yq[:K], yq[K:]))
                    zdd = float(ch.zddot(yq[:K], yq[K:], fq[K:]))
                    if zdd >= 0:
                        break
                    dt = -zd / zdd
                    tq = min(max(tq + dt, t), tnew)
                    if abs(dt) < 1e-12 * max(tq, 1e-6):
                        yq, fq = self.state_at(integ, t, y, tnew, ynew, fnew, hh, tq, Q)
                        zq = float(ch.ztip(yq[:K]))
                        break
                if zq > self.zmax:
                    self.zmax, self.tmax, self.zmax_refined = zq, tq, True


# ----------------------------------------------------------------- one simulation
GAPS_MM = (0.3, 1.0, 3.0, 6.0)


def simulate(K, psi, zeta, feed, gravity, tol, gaps=GAPS_MM, t_end=None, stop_after_gaps=False,
             hmax=None):
    """One dynamic run.  psi in m^2/s, gaps in mm, tol = relative tolerance (the
    integrator's absolute tolerance is tol times the next quantity to be found).
    Returns a dict (times in s, travel in mm)."""
    ch = Chain(K, feed, gravity, zeta)
    th0 = ch.static(0.0) if ch.g else np.zeros(K)
    y0 = np.concatenate((th0, np.zeros(K)))
    t_full = L * L / psi
    if t_end is None:
        t_end = t_full + TAIL_PERIODS * T1
    lfun = lambda t: min(math.sqrt(psi * max(t, 0.0)), L)
    ev = Events(ch, [g * 1e-3 for g in gaps], y0, tol_rel=tol)
    integ = Integrator(ch, lfun, tol * ev.scale(), hmax=(T1 / 4 if hmax is None else hmax))
    # kinks of the coefficients in l: every multiple of h (t_full is the last one)
    bps = list((np.arange(1, K + 1) * ch.h) ** 2 / psi)
    bps[-1] = t_full
    t0 = time.time()
    c0 = time.process_time()
    stop = (lambda: not ev.pending) if stop_after_gaps else None
    t_stop, _ = integ.run(y0, 0.0, t_end, bps, ev, stop=stop)
    return dict(K=K, tol=tol, cpu_s=time.process_time() - c0, wall_s=time.time() - t0,
                z0_mm=float(ch.ztip(th0)) * 1e3,
                t_act={g: (None if ev.found.get(g * 1e-3) is None else float(ev.found[g * 1e-3]))
                       for g in gaps},
                zdot_act={g: (None if ev.zdot_at.get(g * 1e-3) is None else float(ev.zdot_at[g * 1e-3]))
                          for g in gaps},
                z_max_mm=ev.zmax * 1e3, t_max=float(ev.tmax), z_max_refined=ev.zmax_refined,
                t_end=float(t_stop), stats=integ.stats)


# ----------------------------------------------------------------- checks
def check_frequencies(Ks):
    out = {}
    cont2 = (4.694091132974175 / 1.8751040687119611) ** 2
    for K in Ks:
        for name, l, EI, m in (("dry", 0.0, EI_DRY, M_DRY), ("wet", L, EI_WET, M_WET)):
            w = Chain(K).frequencies(l, n=2)
            w1 = BL1 * math.sqrt(EI / (m * L ** 4))
            out[f"{name}_K{K}"] = dict(omega1_chain_rad_s=float(w[0]), omega1_exact_rad_s=w1,
                                      omega1_rel_error=float(w[0] / w1 - 1),
                                      omega2_over_omega1_chain=float(w[1] / w[0]),
                                      omega2_over_omega1_exact=cont2)
    return out


def check_mass_matrix(K=12, seed=1):
    """The O(K) products against the dense matrix, and the dense matrix against the
    kinetic energy of the exact kinematics (fine midpoint quadrature)."""
    rng = np.random.default_rng(seed)
    out = {}
    for feed in ("clamp", "tip"):
        ch = Chain(K, feed, "toward-tape")
        l = 0.37 * L
        P = ch.props(l)
        th = rng.uniform(-0.6, 0.9, K)
        om = rng.normal(size=K)
        v = rng.normal(size=K)
        Md = ch.mass_dense(P, th)
        e1 = np.max(np.abs(Md @ v - ch.Mv(P, th[None], v[None])[0])) / np.max(np.abs(Md @ v))
        # kinetic energy by quadrature along each link
        n = 4000
        h = ch.h
        lo, hi = (0.0, l) if feed == "clamp" else (L - l, L)
        T = 0.0
        base = np.zeros(2)
        for i in range(K):
            xi = (np.arange(n) + 0.5) / n * h
            s = i * h + xi
            m = np.where((s >= lo) & (s <= hi), M_WET, M_DRY)
            vel = np.zeros((2, n))
            for k in range(i):
                vel += (h * om[k] * np.array([-math.sin(th[k]), math.cos(th[k])]))[:, None]
            vel += xi * om[i] * np.array([-math.sin(th[i]), math.cos(th[i])])[:, None]
            T += 0.5 * np.sum(m * (vel ** 2).sum(0)) * h / n
        e2 = abs(0.5 * om @ Md @ om / T - 1)
        out[feed] = dict(Mv_vs_dense_rel=float(e1), dense_vs_kinetic_energy_quadrature_rel=float(e2),
                         note="quadrature: 4000-point midpoint rule per link; the front inside a link "
                              "limits it to ~1e-7")
    return out


def check_static_sag(Ks):
    el = Elastica("clamp")
    z, x, th, M0 = el.solve(0.0)
    lin = M_DRY * G * L ** 4 / (8 * EI_DRY)
    out = dict(elastica_dry_sag_mm=z * 1e3, elastica_tip_angle_rad=th,
               small_rotation_qL4_over_8EI_mm=lin * 1e3, docs_value_mm=0.063)
    for K in Ks:
        ch = Chain(K, "clamp", "toward-tape")
        zc = float(ch.ztip(ch.static(0.0)))
        out[f"chain_K{K}_sag_mm"] = zc * 1e3
        out[f"chain_K{K}_rel_error"] = zc / z - 1
    # a wet strip under its weight, both feeds, half wet
    for feed in ("clamp", "tip"):
        el = Elastica(feed)
        z, *_ = el.solve(0.5 * L)
        for K in Ks:
            ch = Chain(K, feed, "toward-tape")
            zc = float(ch.ztip(ch.static(0.5 * L)))
            out[f"{feed}_half_wet_elastica_mm"] = z * 1e3
            out[f"{feed}_half_wet_chain_K{K}_rel_error"] = zc / z - 1
    return out


def check_quasi_static_limit(K, tol, zeta=0.05):
    psi = 0.1e-6
    gap = 3.0
    qs = QuasiStatic("clamp", "none")
    l_act = qs.first_crossing(gap * 1e-3)
    t_qs = l_act ** 2 / psi
    r = simulate(K, psi, zeta, "clamp", "none", tol, gaps=(gap,), t_end=1.2 * t_qs,
                 stop_after_gaps=True, hmax=np.inf)
    t_dyn = r["t_act"][gap]
    return dict(psi_mm2_s=0.1, zeta=zeta, gap_mm=gap, K=K, tol=tol,
                actuation_time_dynamic_s=t_dyn, actuation_time_arc_closed_form_s=t_qs,
                rel_diff=t_dyn / t_qs - 1,
                expected_dynamic_lag_rel=2 * zeta / OMEGA1 / t_qs,
                steps=r["stats"]["steps"], cpu_s=r["cpu_s"])


# ----------------------------------------------------------------- driver
def _task(args):
    key, K, tol = args
    psi_mm, zeta, feed, gravity = key
    r = simulate(K, psi_mm * 1e-6, zeta, feed, gravity, tol)
    return key, K, tol, r


def spatial_estimate(q1, q2, q3):
    """Error estimate of q3 from three grid levels (K, 2K, 4K)."""
    if q1 is None or q2 is None or q3 is None:
        return dict(u=None, ratio=None)
    d1, d2 = q2 - q1, q3 - q2
    if d2 == 0:
        return dict(u=abs(d1) / 3, ratio=None)
    r = abs(d1 / d2)
    if r > 1.25:
        u = max(abs(d2) / 3, abs(d2) / (r - 1))
    else:
        u = 4 * max(abs(d1), abs(d2))
    return dict(u=u, ratio=r if d1 * d2 >= 0 else -r)


def temporal_estimate(a, b):
    if a is None or b is None:
        return None if (a is None) != (b is None) else 0.0
    return abs(a - b)


def rel(a, b):
    if a is None and b is None:
        return 0.0
    if a is None or b is None:
        return None
    return abs(a - b) / abs(a)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smoke run: coarse, few cases")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reuse", action="store_true",
                    help="reuse the runs cached in /tmp by an earlier (interrupted) invocation")
    args = ap.parse_args()
    t_start = time.time()
    c_start = time.process_time()
    if args.quick:
        K_COARSE, K_MID, K_FINE, TOL, TOL_FINE = 10, 20, 40, 1e-4, 1e-5
        cases = [(psi, 0.05, feed, gr) for psi in (100.0, 1000.0) for feed in ("clamp", "tip")
                 for gr in ("none",)] + [(300.0, 0.2, "clamp", "toward-tape")]
        out_name = "/tmp/dynamic_strip_quick.json"
    else:
        K_COARSE, K_MID, K_FINE, TOL, TOL_FINE = 80, 160, 320, 1e-5, 1e-6
        cases = [(psi, zeta, feed, gr) for gr in ("none", "toward-tape") for psi in (30.0, 100.0, 300.0, 1000.0)
                 for zeta in (0.05, 0.2) for feed in ("clamp", "tip")]
        out_name = "dynamic_strip.json"
    # runs: (K_FINE, TOL) reported; K_COARSE, K_MID, K_FINE at TOL for the spatial
    # estimate; (K_MID, TOL) vs (K_MID, TOL_FINE) for the time-tolerance estimate
    runs = [(K_FINE, TOL), (K_MID, TOL), (K_COARSE, TOL), (K_MID, TOL_FINE)]
    tasks = [(key, K, tol) for key in cases for (K, tol) in runs]
    # longest first (rough cost model), for the load balance of the pool
    tasks.sort(key=lambda a: -(a[1] / K_COARSE) ** 1.6 * (4.0 if a[2] < TOL else 1.0)
               * (1.0 if a[0][2] == "clamp" else 0.4))
    results = {}
    n_reused = 0
    cache = os.path.join("/tmp", "dynamic_strip_runs%s.pkl" % ("_quick" if args.quick else ""))
    if args.reuse and os.path.exists(cache):
        with open(cache, "rb") as f:
            results = pickle.load(f)
        tasks = [t for t in tasks if t not in results]
    n_reused = len(results)
    print(f"{len(tasks)} runs on {args.workers} worker(s)", flush=True)
    if not tasks:
        pass
    elif args.workers > 1:
        import multiprocessing as mp
        with mp.get_context("fork").Pool(args.workers) as pool:
            for key, K, tol, r in pool.imap_unordered(_task, tasks):
                results[(key, K, tol)] = r
                print(f"  {key} K={K} tol={tol:g}: {r['cpu_s']:.1f} s cpu, {r['stats']['steps']} steps",
                      flush=True)
    else:
        for t in tasks:
            key, K, tol, r = _task(t)
            results[(key, K, tol)] = r
            print(f"  {key} K={K} tol={tol:g}: {r['cpu_s']:.1f} s cpu", flush=True)
    sim_cpu = sum(r["cpu_s"] for r in results.values())
    with open(cache, "wb") as f:
        pickle.dump(results, f)

    # quasi-static events (in wetted length: independent of psi and zeta)
    qs_cache = {}
    for feed in ("clamp", "tip"):
        for gr in ("none", "toward-tape"):
            if not any(c[2] == feed and c[3] == gr for c in cases):
                continue
            qs = QuasiStatic(feed, gr)
            lg = {g: qs.first_crossing(g * 1e-3) for g in GAPS_MM}
            zmax, lmax = qs.maximum()
            qs_cache[(feed, gr)] = dict(l_act=lg, z_max=zmax, l_max=lmax, z0=qs.z(0.0))

    entries = []
    for key in cases:
        psi_mm, zeta, feed, gr = key
        psi = psi_mm * 1e-6
        R3 = results[(key, K_FINE, TOL)]        # reported
        R2 = results[(key, K_MID, TOL)]
        R1 = results[(key, K_COARSE, TOL)]
        R2f = results[(key, K_MID, TOL_FINE)]
        q = qs_cache[(feed, gr)]
        zs = spatial_estimate(R1["z_max_mm"], R2["z_max_mm"], R3["z_max_mm"])
        zt = temporal_estimate(R2["z_max_mm"], R2f["z_max_mm"])
        tms = spatial_estimate(R1["t_max"], R2["t_max"], R3["t_max"])
        tmt = temporal_estimate(R2["t_max"], R2f["t_max"])
        for g in GAPS_MM:
            ts = spatial_estimate(R1["t_act"][g], R2["t_act"][g], R3["t_act"][g])
            tt = temporal_estimate(R2["t_act"][g], R2f["t_act"][g])
            ta = R3["t_act"][g]
            u_t = None if (ts["u"] is None or tt is None) else (ts["u"] + tt) / ta
            u_z = None if (zs["u"] is None or zt is None) else (zs["u"] + zt) / R3["z_max_mm"]
            unc = None if (u_t is None or u_z is None) else max(u_t, u_z)
            if ta is None and all(r["t_act"][g] is None for r in (R1, R2, R2f)):
                unc = None if u_z is None else u_z      # never reached in any run
            lq = q["l_act"][g]
            zd = R3["zdot_act"][g]
            entries.append(dict(
                psi_mm2_s=psi_mm, zeta=zeta, feed=feed, gravity=gr, gap_mm=g,
                actuation_time_s=ta,
                actuation_time_quasi_static_s=None if lq is None else lq * lq / psi,
                tip_travel_max_mm=R3["z_max_mm"],
                tip_travel_max_time_s=R3["t_max"],
                tip_travel_max_quasi_static_mm=q["z_max"] * 1e3,
                uncertainty_rel=unc,
                actuation_time_uncertainty_rel=u_t,
                tip_travel_max_uncertainty_rel=u_z,
                tip_travel_max_time_uncertainty_rel=None if (tms["u"] is None or tmt is None)
                else (tms["u"] + tmt) / R3["t_max"],
                actuation_time_by_run_s={f"K{K_COARSE}": R1["t_act"][g], f"K{K_MID}": R2["t_act"][g],
                                         f"K{K_FINE}": ta, f"K{K_MID}_tol{TOL_FINE:g}": R2f["t_act"][g]},
                actuation_time_spatial_ratio=ts["ratio"],
                tip_travel_max_by_run_mm={f"K{K_COARSE}": R1["z_max_mm"], f"K{K_MID}": R2["z_max_mm"],
                                          f"K{K_FINE}": R3["z_max_mm"],
                                          f"K{K_MID}_tol{TOL_FINE:g}": R2f["z_max_mm"]},
                tip_velocity_at_actuation_mm_s=None if zd is None else zd * 1e3,
                actuation_time_condition=None if (zd is None or ta is None or zd <= 0)
                else g * 1e-3 / (zd * ta),
                tip_travel_initial_mm=R3["z0_mm"],
                wetted_length_at_quasi_static_actuation_mm=None if lq is None else lq * 1e3,
                full_wetting_time_s=L * L / psi,
                t_end_s=R3["t_end"],
            ))

    checks = dict(
        convergence=dict(
            runs=dict(reported=f"K={K_FINE}, tol={TOL:g}",
                      spatial=f"K={K_COARSE}, {K_MID}, {K_FINE} at tol={TOL:g}: with d1 = q({K_MID}) - "
                              f"q({K_COARSE}), d2 = q({K_FINE}) - q({K_MID}), r = |d1/d2|: u_space = "
                              "max(|d2|/3, |d2|/(r - 1)) if r > 1.25, else 4 max(|d1|, |d2|)",
                      temporal=f"u_time = |q(K={K_MID}, tol={TOL:g}) - q(K={K_MID}, tol={TOL_FINE:g})|",
                      uncertainty_rel="(u_space + u_time)/|q|, the larger of the actuation time's and the "
                                      "maximum travel's"),
            max_uncertainty_rel=max((e["uncertainty_rel"] for e in entries
                                     if e["uncertainty_rel"] is not None), default=None),
            entries_over_1e_4=sum(1 for e in entries if e["uncertainty_rel"] is None
                                  or e["uncertainty_rel"] > 1e-4),
            entries=len(entries)),
        free_vibration=check_frequencies((K_COARSE, K_MID, K_FINE)),
        mass_matrix=check_mass_matrix(),
        static_sag_with_weight=check_static_sag((K_COARSE, K_MID, K_FINE)),
        quasi_static_limit=[check_quasi_static_limit(K_FINE, TOL_FINE, z) for z in (0.05, 0.2)],
    )
    model = dict(
        L_m=L, width_m=WIDTH, h_paper_m=H_P, E_dry_Pa=E_DRY, E_wet_Pa=E_WET, eps_max=EPS,
        hygro_exponent=1.0, basis_weight_kg_m2=BASIS, porosity=POROSITY, h_tape_m=H_T,
        E_tape_Pa=E_T, rho_tape_kg_m3=RHO_T, rho_water_kg_m3=RHO_W, g_m_s2=G,
        kappa_h_1_m=KAPPA, EI_wet_Nm2=EI_WET, EI_dry_Nm2=EI_DRY, m_wet_kg_m=M_WET,
        m_dry_kg_m=M_DRY, omega1_rad_s=OMEGA1, T1_s=T1, f1_wet_Hz=OMEGA1 / (2 * math.pi),
        omega1_dry_rad_s=OMEGA1_DRY, damping_c_over_zeta_1_s=2 * OMEGA1,
        z_tip_full_wet_arc_mm=z_arc(L, "clamp") * 1e3,
        front="l(t) = min(sqrt(psi t), L); clamp feed wet on [0, l], tip feed wet on [L - l, L]",
        gravity_sign="toward-tape: weight m g along +z (the curl direction), z measured from the flat "
                     "unloaded line; none: no weight",
        tail_periods=TAIL_PERIODS,
        readings=dict(
            gravity="'toward-tape' = the weight m g per length along +z, the side the wet strip curls "
                    "to (docs/model.md Orientation: +g cos(alpha) across the strip, level strip); the "
                    "dry sag is then +0.0633 mm and the weight adds to the curl",
            travel="z of the rod's reference line (the statement's 'mid-plane') at s = L, measured "
                   "from the flat unloaded clamp tangent; no offset between the mid-plane and the "
                   "modulus-weighted neutral axis is modelled (a Kirchhoff rod has one line)",
            inertia="d'Alembert with the current mass: M(th, t) th_tt + centripetal terms = Q; no "
                    "dM/dt th_t term (m r_tt as written: the water joins at rest relative to the "
                    "strip and brings no momentum)",
            damping="force -c m r_t per length with the current (wet or dry) m and c = 2 zeta omega1, "
                    "omega1 of the fully wet strip, constant in time",
            initial_state="at rest in the chain's own static equilibrium (flat; with weight its "
                          "sagged dry shape, 1e-5 from the continuum elastica at K = 320), so the "
                          "run starts without a spurious transient",
            actuation="first time z_tip >= gap over [0, t_full + 30 T1]; never reached -> null",
            maximum="max of z_tip over [0, t_full + 30 T1], refined to the local maximum; the "
                    "quasi-static maximum is the max over the wetted length l in [0, L]",
            quasi_static="arcs (no weight) or the exact elastica under the weight at each wetted "
                         "length; t = l^2/psi"),
        discretisation=dict(
            space=f"chain of K rigid links, K = {K_FINE} reported ({K_COARSE} and {K_MID} for the error estimate); joint "
                  "compliance and eigen-rotation = hat-weighted integrals of 1/EI and kappa_h, link "
                  "masses exact, all split exactly at the front",
            time="Radau IIA order 5 (own implementation), error in the modal-displacement norm, "
                 f"absolute tolerance = tol x (smallest pending gap, or {z_arc(L, 'clamp')*1e3:.4f} mm "
                 "once all are found); step boundaries at every front crossing of a node",
            K_reported=K_FINE, tol_reported=TOL, K_levels=[K_COARSE, K_MID, K_FINE],
            tol_check=[TOL, TOL_FINE]),
    )
    run_info = {f"psi={k[0]:g} zeta={k[1]:g} feed={k[2]} gravity={k[3]} K={K} tol={tol:g}": dict(cpu_s=r["cpu_s"], wall_s=r["wall_s"], **r["stats"],
                                             z_max_refined=r["z_max_refined"])
                for (k, K, tol), r in results.items()}
    doc = {"_model": model, "_checks": checks, "cases": entries, "_runs": run_info,
           "_timing": dict(wall_s=time.time() - t_start, simulation_cpu_s_total=sim_cpu,
                           simulation_wall_s_total=sum(r["wall_s"] for r in results.values()),
                           runs_reused_from_cache=n_reused,
                           main_process_cpu_s=time.process_time() - c_start,
                           workers=args.workers)}
    path = os.path.join(HERE, out_name)
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
    # summary
    print(f"\nwrote {path}  ({time.time() - t_start:.0f} s wall, {sim_cpu:.0f} s simulation cpu)")
    print(f"{'psi':>6} {'zeta':>5} {'feed':>5} {'grav':>6} {'gap':>4} {'t_act':>12} {'t_qs':>12} "
          f"{'zmax':>9} {'zmax_qs':>9} {'unc':>8}")
    for e in entries:
        f = lambda v, fmt: ("-" if v is None else fmt % v)
        print(f"{e['psi_mm2_s']:6g} {e['zeta']:5g} {e['feed']:>5} {e['gravity'][:6]:>6} {e['gap_mm']:4g} "
              f"{f(e['actuation_time_s'], '%12.7g')} {f(e['actuation_time_quasi_static_s'], '%12.7g')} "
              f"{e['tip_travel_max_mm']:9.6f} {e['tip_travel_max_quasi_static_mm']:9.6f} "
              f"{f(e['uncertainty_rel'], '%8.1e')}")
    print(json.dumps(checks, indent=1))


if __name__ == "__main__":
    main()

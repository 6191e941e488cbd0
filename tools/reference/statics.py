#!/usr/bin/env python3
"""Independent numerical reference for the bmac paper/tape bilayer cantilever (B-MaC).

Built only from the physics below (numpy + scipy), not from the Rust source.
All quantities SI inside; the table/JSON give mm, s, N, N m^2 as labelled.

Equations solved
----------------
Materials (a = saturation, binary: 1 wet, 0 dry):
    E_p(a)   = E_dry exp(-B a),  B = ln(E_dry/E_wet)
    eps(a)   = eps_max a^A                       (paper only)
    kappa_h  = 6 eps (1+m)^2 / (h [3(1+m)^2 + (1+mn)(m^2 + 1/(mn))])
               m = h_p/h_t, n = E_p/E_t, h = h_p + h_t       (Timoshenko)
    EI       = w (D - S^2/A),  A = sum E_i h_i, S = sum E_i (z1^2-z0^2)/2,
               D = sum E_i (z1^3-z0^3)/3          (bonded transformed section)
    m(a)     = w (basis_weight + rho_t h_t + rho_w phi h_p a)

Exact elastica, inextensible, clamp theta(0)=x(0)=z(0)=0, dead loads.
With V(s) = (Vx, Vz)(s) = F_tip + int_s^L q ds' (resultant of the loads beyond s)
    theta' = kappa_h(s) + M/EI(s),   x' = cos theta,   z' = sin theta
    M'     = -cos(theta) Vz + sin(theta) Vx,          M(L) = 0
(M(s) = sum over loads beyond s of (x'-x) F_z - (z'-z) F_x.)  Solved by
shooting on M0 = M(0) with Newton; the variational equations
    dtheta' = dM/EI,   dM' = (sin(theta) Vz + cos(theta) Vx) dtheta,
    dtheta(0) = 0, dM(0) = 1
give dM(L)/dM0.  They are also the Jacobi equation of the second variation
Q = int EI dtheta'^2 + (sin th Vz + cos th Vx) dtheta^2 ds; the equilibrium is
stable (no focal point) iff dM(s) > 0 on [0, L] ("min dM(s)/dM0" below).
Integration: fixed-step classical RK4, steps aligned with the wetting front,
checked by halving the step (Richardson), and cross-checked with scipy DOP853
(rtol 1e-13).  Loads are followed by continuation from the unloaded state so
that the branch reported is the one connected to the unloaded strip.

Loads: axial tip load N: F_tip = (N, 0).  Gravity with incline alpha, tape face
down: q = m(a(s)) g (-sin alpha, +cos alpha); horizontal "toward-tape" q=(0,+mg),
"away-from-tape" q = (0, -mg).

Wetting front (sharp, Darcy + capillary pressure P_c = psi phi mu/(2k)):
    phi dl/dt = (k/mu)(P_c - rho g sin(alpha) l)/l
 => t(l) = (l^2/a) f(x),  a = psi/2, b = k rho g sin(alpha)/(mu phi),
    x = b l/a, f(x) = (-x - ln(1-x))/x^2   (f(0) = 1/2, so t = l^2/psi),
    rise height H = P_c/(rho g sin alpha); l(t) by inverting t(l) (brentq).
Multi-segment path (no gravity), segment j starting at s_j:
    (sum_{i<j} l_i w_j/w_i + (s - s_j)) ds = (psi/2) dt
 => t = T_j + (2/psi)(C_j x + x^2/2),  x = s - s_j.
Bosanquet-type inertia (case 7): the liquid moves at the pore velocity u/phi (u the Darcy
velocity), so its momentum per unit pore volume is rho u/phi, against the Darcy drag mu u/k:
    (rho/phi) l du/dt = P_c - mu l u/k,  dl/dt = u/phi,  tau = rho k/(mu phi);
 in units T = t/tau, L = l/sqrt(psi tau): L dU/dT = 1/2 - L U, dL/dT = U,
 integrated as (L, w=LU, D=T-L^2) so that the delay D is integrated directly.
"""
import json
import math
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

HERE = os.path.dirname(os.path.abspath(__file__))

# ----------------------------------------------------------------------------
# Seed parameters (SI)
# ----------------------------------------------------------------------------
G = 9.80665
SEED = dict(
    L=20e-3, w=4e-3,
    h_p=220e-6, E_dry=286e6, E_wet=20e6, eps_max=0.008, A_exp=1.0,
    basis=85e-3, phi=0.75, psi=8.344e-6, k=2e-12,
    h_t=58e-6, E_t=300e6, rho_t=1440.0,
    rho_w=998.2, mu=1.002e-3, sigma=72.7e-3,
)


def paper_modulus(p, a):
    B = math.log(p["E_dry"] / p["E_wet"])
    return p["E_dry"] * math.exp(-B * a)


def hygro_strain(p, a):
    return p["eps_max"] * a ** p["A_exp"] if a > 0 else 0.0


def kappa_timoshenko(eps, E1, h1, E2, h2):
    m = h1 / h2
    n = E1 / E2
    h = h1 + h2
    return 6.0 * eps * (1 + m) ** 2 / (h * (3 * (1 + m) ** 2 + (1 + m * n) * (m * m + 1.0 / (m * n))))


def bonded_EI(w, layers):
    """layers: list of (E, thickness) stacked from z=0 upward."""
    A = S = D = 0.0
    z0 = 0.0
    for E, t in layers:
        z1 = z0 + t
        A += E * t
        S += E * (z1 ** 2 - z0 ** 2) / 2
        D += E * (z1 ** 3 - z0 ** 3) / 3
        z0 = z1
    return w * (D - S * S / A)


def props(p, a):
    """(kappa_h, EI, mass per length) of the bonded strip at saturation a."""
    Ep = paper_modulus(p, a)
    kap = kappa_timoshenko(hygro_strain(p, a), Ep, p["h_p"], p["E_t"], p["h_t"])
    EI = bonded_EI(p["w"], [(Ep, p["h_p"]), (p["E_t"], p["h_t"])])
    m = p["w"] * (p["basis"] + p["rho_t"] * p["h_t"] + p["rho_w"] * p["phi"] * p["h_p"] * a)
    return kap, EI, m


def capillary_pressure(p):
    return p["psi"] * p["phi"] * p["mu"] / (2 * p["k"])


# ----------------------------------------------------------------------------
# Elastica with dead loads
# ----------------------------------------------------------------------------
class Beam:
    """Piecewise-uniform strip; segments = [(length, kappa_h, EI, m), ...] from the clamp."""

    def __init__(self, segments, F_tip=(0.0, 0.0), gvec=(0.0, 0.0)):
        self.segs = []
        s = 0.0
        for (ln, kap, EI, m) in segments:
            if ln <= 0:
                continue
            self.segs.append([s, s + ln, kap, EI, m])
            s += ln
        self.L = s
        self.EImin = min(sg[3] for sg in self.segs)
        self.F = F_tip
        self.g = gvec
        self.set_scale(1.0)

    def set_scale(self, lam):
        """Scale all loads by lam (continuation parameter)."""
        self.lam = lam
        Fx, Fz = lam * self.F[0], lam * self.F[1]
        gx, gz = lam * self.g[0], lam * self.g[1]
        # resultant at the end of each segment, going from the tip
        Vx, Vz = Fx, Fz
        for seg in reversed(self.segs):
            seg[5:] = []
            seg += [Vx, Vz, gx * seg[4], gz * seg[4]]  # V at seg end, q (per length)
            Vx += gx * seg[4] * (seg[1] - seg[0])
            Vz += gz * seg[4] * (seg[1] - seg[0])

    # --- fixed-step RK4 ------------------------------------------------------
    def integrate(self, M0, n=2048, record=None):
        """RK4 from the clamp with ~n steps over L. Returns dict of end values."""
        th = x = z = dth = 0.0
        M = M0
        dM = 1.0
        minDM = 1.0
        at = {}
        cos, sin = math.cos, math.sin
        for (s0, s1, kap, EI, m, Vxe, Vze, qx, qz) in self.segs:
            ns = max(4, int(math.ceil(n * (s1 - s0) / self.L)))
            h = (s1 - s0) / ns
            iEI = 1.0 / EI

            def f(s, th, M, dth, dM):
                c, sn = cos(th), sin(th)
                Vx = Vxe + qx * (s1 - s)
                Vz = Vze + qz * (s1 - s)
                return (kap + M * iEI, -c * Vz + sn * Vx, c, sn, dM * iEI,
                        (sn * Vz + c * Vx) * dth)

            s = s0
            for i in range(ns):
                k1 = f(s, th, M, dth, dM)
                hh = 0.5 * h
                k2 = f(s + hh, th + hh * k1[0], M + hh * k1[1], dth + hh * k1[4], dM + hh * k1[5])
                k3 = f(s + hh, th + hh * k2[0], M + hh * k2[1], dth + hh * k2[4], dM + hh * k2[5])
                k4 = f(s + h, th + h * k3[0], M + h * k3[1], dth + h * k3[4], dM + h * k3[5])
                h6 = h / 6.0
                th += h6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
                M += h6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
                x += h6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
                z += h6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
                dth += h6 * (k1[4] + 2 * k2[4] + 2 * k3[4] + k4[4])
                dM += h6 * (k1[5] + 2 * k2[5] + 2 * k3[5] + k4[5])
                s = s0 + (i + 1) * h
                if dM < minDM:
                    minDM = dM
            at[s1] = (x, z, th)
        return dict(theta=th, M=M, x=x, z=z, dth=dth, dM=dM, minDM=minDM, at=at)

    # --- DOP853 cross-check --------------------------------------------------
    def integrate_dop(self, M0, rtol=1e-13):
        y = np.array([0.0, M0, 0.0, 0.0, 0.0, 1.0])
        for (s0, s1, kap, EI, m, Vxe, Vze, qx, qz) in self.segs:
            def f(s, y):
                th, M, x, z, dth, dM = y
                c, sn = math.cos(th), math.sin(th)
                Vx = Vxe + qx * (s1 - s)
                Vz = Vze + qz * (s1 - s)
                return [kap + M / EI, -c * Vz + sn * Vx, c, sn, dM / EI, (sn * Vz + c * Vx) * dth]
            sol = solve_ivp(f, (s0, s1), y, method="DOP853", rtol=rtol,
                            atol=[1e-15, 1e-20, 1e-17, 1e-17, 1e-12, 1e-12])
            y = sol.y[:, -1]
        return dict(theta=y[0], M=y[1], x=y[2], z=y[3], dM=y[5])

    def newton(self, M0, n=2048, integ=None, tol=1e-15, maxit=60):
        integ = integ or (lambda M: self.integrate(M, n))
        for it in range(maxit):
            r = integ(M0)
            step = r["M"] / r["dM"]
            # damp huge steps
            lim = 0.3 * self.EImin / self.L
            if abs(step) > lim:
                step = math.copysign(lim, step)
            M0 -= step
            if abs(step) <= tol * (abs(M0) + 1e-12):
                return M0, integ(M0)
        raise RuntimeError("Newton did not converge")

    def solve(self, n=2048, steps=10, M0_guess=None):
        """Continuation in the load scale from 0 to 1; returns (M0, end dict)."""
        if M0_guess is not None:
            self.set_scale(1.0)
            M0, r = self.newton(M0_guess, n)
            return M0, r
        hist = []
        M0 = 0.0
        for j in range(1, steps + 1):
            lam = j / steps
            self.set_scale(lam)
            if len(hist) >= 2:
                guess = 2 * hist[-1] - hist[-2]
            elif hist:
                guess = hist[-1]
            else:
                guess = 0.0
            M0, r = self.newton(guess, n)
            hist.append(M0)
        return M0, r


def solve_checked(beam, steps=10, n=2048):
    """Solve with n and n/2 steps (halving check) and with DOP853. Returns
    (M0, result at n, Richardson-relative change, DOP853 relative change)."""
    M0, r = beam.solve(n=n, steps=steps)
    M0h, rh = beam.newton(M0, n=n // 2)
    _, rd = beam.newton(M0, integ=lambda M: beam.integrate_dop(M))
    rel = lambda a, b: abs(a - b) / max(abs(b), 1e-30)
    conv = max(rel(rh["z"], r["z"]), rel(rh["x"], r["x"]))
    dop = max(rel(rd["z"], r["z"]), rel(rd["x"], r["x"]))
    return M0, r, conv, dop


# ----------------------------------------------------------------------------
# Washburn
# ----------------------------------------------------------------------------
def washburn_t(p, l, sin_alpha=0.0):
    """Time for the sharp front to reach l (clamp feed, incline alpha)."""
    a = p["psi"] / 2
    b = p["k"] * p["rho_w"] * G * sin_alpha / (p["mu"] * p["phi"])
    x = b * l / a
    if x >= 1.0:
        return math.inf
    if abs(x) < 1e-4:
        f = sum(x ** (j - 2) / j for j in range(2, 12))
    else:
        f = (-x - math.log1p(-x)) / (x * x)
    return l * l / a * f


def washburn_l(p, t, sin_alpha=0.0, lmax=1.0):
    """Invert t(l) numerically."""
    a = p["psi"] / 2
    b = p["k"] * p["rho_w"] * G * sin_alpha / (p["mu"] * p["phi"])
    hi = min(lmax, 0.999999999 * a / b) if b > 0 else lmax
    return brentq(lambda l: washburn_t(p, l, sin_alpha) - t, 0.0, hi, xtol=1e-16, rtol=1e-15)


# ----------------------------------------------------------------------------
# Cases
# ----------------------------------------------------------------------------
R = {}        # results: case -> {quantity: value}
UNITS = {}    # (case, quantity) -> unit
CHECKS = {}   # convergence diagnostics


def put(case, qty, val, unit):
    R.setdefault(case, {})[qty] = val
    UNITS[(case, qty)] = unit


def strip_beam(p, l_wet, F=(0.0, 0.0), gvec=(0.0, 0.0), feed="clamp"):
    kw, EIw, mw = props(p, 1.0)
    kd, EId, md = props(p, 0.0)
    wet = (l_wet, kw, EIw, mw)
    dry = (p["L"] - l_wet, kd, EId, md)
    segs = [wet, dry] if feed == "clamp" else [dry, wet]
    return Beam(segs, F, gvec)


def case1(p):
    kw, EIw, mw = props(p, 1.0)
    kd, EId, md = props(p, 0.0)
    c = "1_properties"
    put(c, "kappa_h_wet", kw, "1/m")
    put(c, "kappa_h_dry", kd, "1/m")
    put(c, "EI_dry", EId, "N m^2")
    put(c, "EI_wet", EIw, "N m^2")
    put(c, "EI_wet_sum_of_layers(not used)",
        p["w"] * (p["E_wet"] * p["h_p"] ** 3 + p["E_t"] * p["h_t"] ** 3) / 12, "N m^2")
    put(c, "m_dry", md, "kg/m")
    put(c, "m_wet", mw, "kg/m")
    put(c, "P_euler_dry", math.pi ** 2 * EId / (4 * p["L"] ** 2), "N")
    put(c, "P_euler_wet", math.pi ** 2 * EIw / (4 * p["L"] ** 2), "N")
    put(c, "P_c_capillary_pressure", capillary_pressure(p), "Pa")
    put(c, "rise_height_vertical", capillary_pressure(p) / (p["rho_w"] * G) * 1e3, "mm")
    # unloaded full-wet arc, closed form
    put(c, "z_tip_wet_unloaded_closed_form", (1 - math.cos(kw * p["L"])) / kw * 1e3, "mm")
    put(c, "t_full_wet_no_gravity", p["L"] ** 2 / p["psi"], "s")


def case2(p):
    c = "2_axial_full_wet"
    Pe = math.pi ** 2 * props(p, 1.0)[1] / (4 * p["L"] ** 2)
    loads = [("N=+1e-3", 1e-3), ("N=-1e-3", -1e-3), ("N=-1.5e-3", -1.5e-3),
             ("N=-2e-3", -2e-3), ("N=-0.99Pe", -0.99 * Pe), ("N=-1.01Pe", -1.01 * Pe)]
    # linear response of the wet arc to a dead axial tip load, two ways
    from scipy.integrate import quad
    kw, EIw, _ = props(p, 1.0)
    L = p["L"]
    zf = lambda s: (1 - math.cos(kw * s)) / kw
    inner = lambda s: zf(L) * s - (s / kw - math.sin(kw * s) / kw ** 2)  # int_0^s (z_L - z)
    lin = -quad(lambda s: math.cos(kw * s) * inner(s), 0, L, epsabs=0, epsrel=1e-13)[0] / EIw
    put(c, "dz_tip/dN at N=0 (quadrature)", lin * 1e3, "mm/N")
    dN = 1e-7
    zp = strip_beam(p, L, F=(dN, 0.0)).solve(steps=1)[1]["z"]
    zm = strip_beam(p, L, F=(-dN, 0.0)).solve(steps=1)[1]["z"]
    put(c, "dz_tip/dN at N=0 (elastica, central difference)", (zp - zm) / (2 * dN) * 1e3, "mm/N")
    for name, N in loads:
        b = strip_beam(p, p["L"], F=(N, 0.0))
        M0, r, conv, dop = solve_checked(b, steps=40 if N < 0 else 10)
        put(c, f"{name} N", N, "N")
        put(c, f"{name} z_tip", r["z"] * 1e3, "mm")
        put(c, f"{name} x_tip", r["x"] * 1e3, "mm")
        put(c, f"{name} theta_tip", r["theta"], "rad")
        put(c, f"{name} M0", M0, "N m")
        if N < 0:
            put(c, f"{name} dM(L)/dM0", r["dM"], "-")
            put(c, f"{name} min_s dM(s)/dM0", r["minDM"], "-")
        CHECKS[f"{c} {name}"] = dict(rel_change_on_halving=conv, rel_diff_DOP853=dop)
        zmax, lmax = max_over_wetting(p, F=(N, 0.0))
        put(c, f"{name} max z_tip over clamp-fed wetting", zmax * 1e3, "mm")
        put(c, f"{name} wetted length at that max", lmax * 1e3, "mm")


def case3(p):
    c = "3_axial_partly_wet"
    for l in (5e-3, 10e-3, 15e-3):
        for N in (-1e-3, 1e-3):
            name = f"l={l*1e3:g}mm N={N:+g}"
            b = strip_beam(p, l, F=(N, 0.0))
            M0, r, conv, dop = solve_checked(b, steps=20)
            put(c, f"{name} z_tip", r["z"] * 1e3, "mm")
            put(c, f"{name} z_front", r["at"][l][1] * 1e3, "mm")
            if N < 0:
                put(c, f"{name} dM(L)/dM0", r["dM"], "-")
            CHECKS[f"{c} {name}"] = dict(rel_change_on_halving=conv, rel_diff_DOP853=dop)


def case4(p):
    c = "4_gravity_horizontal"
    for l in (0.0, 5e-3, 10e-3, 15e-3, 20e-3):
        b = strip_beam(p, l, gvec=(0.0, G))
        M0, r, conv, dop = solve_checked(b, steps=5)
        put(c, f"toward l={l*1e3:g}mm z_tip", r["z"] * 1e3, "mm")
        CHECKS[f"{c} toward l={l*1e3:g}"] = dict(rel_change_on_halving=conv, rel_diff_DOP853=dop)
        if l == 0.0:
            md = props(p, 0.0)[2]
            EId = props(p, 0.0)[1]
            lin = md * G * p["L"] ** 4 / (8 * EId)
            put(c, "dry sag qL^4/(8EI)", lin * 1e3, "mm")
            put(c, "dry sag exact/linear - 1", r["z"] / lin - 1, "-")
    b = strip_beam(p, p["L"], gvec=(0.0, -G))
    M0, r, conv, dop = solve_checked(b, steps=5)
    put(c, "away l=20mm z_tip", r["z"] * 1e3, "mm")
    CHECKS[f"{c} away l=20"] = dict(rel_change_on_halving=conv, rel_diff_DOP853=dop)


def ztip_of_l(p, l, gvec, F=(0.0, 0.0), n=2048, guess=None, feed="clamp"):
    b = strip_beam(p, l, F=F, gvec=gvec, feed=feed)
    if guess is None:
        M0, r = b.solve(n=n, steps=4)
    else:
        M0, r = b.solve(n=n, M0_guess=guess)
    return r["z"], M0


def first_crossing(p, gap, gvec, F=(0.0, 0.0), n=2048, ngrid=81):
    """Smallest wetted length l (clamp feed) with z_tip(l) = gap, or None."""
    ls = np.linspace(0.0, p["L"], ngrid)
    prev = None
    guess = None
    for l in ls:
        z, guess = ztip_of_l(p, l, gvec, F, n, guess)
        if z >= gap:
            lo = prev[0]
            gl = [guess]

            def fz(ll):
                zz, gl[0] = ztip_of_l(p, ll, gvec, F, n, gl[0])
                return zz - gap
            return brentq(fz, lo, l, xtol=1e-16, rtol=1e-15)
        prev = (l, z)
    return None


def max_over_wetting(p, gvec=(0.0, 0.0), F=(0.0, 0.0), n=2048, ngrid=81):
    """max over the clamp-fed wetting history (l from 0 to L) of z_tip; (zmax, l_at_max)."""
    from scipy.optimize import minimize_scalar
    ls = np.linspace(0.0, p["L"], ngrid)
    zs, gs = [], []
    guess = None
    for l in ls:
        z, guess = ztip_of_l(p, l, gvec, F, n, guess)
        zs.append(z)
        gs.append(guess)
    i = int(np.argmax(zs))
    if i == ngrid - 1:
        return zs[i], p["L"]
    gl = [gs[i]]

    def negz(ll):
        zz, gl[0] = ztip_of_l(p, ll, gvec, F, n, gl[0])
        return -zz
    r = minimize_scalar(negz, bounds=(ls[max(i - 1, 0)], ls[i + 1]), method="bounded",
                        options=dict(xatol=1e-12))
    return -r.fun, r.x


def case5(p, gap=3e-3):
    c = "5_incline"
    for adeg in (30, 60, 90, -90, "none"):
        if adeg == "none":
            sa, gvec, tag = 0.0, (0.0, 0.0), "no-gravity"
        else:
            a = math.radians(adeg)
            sa = {90: 1.0, -90: -1.0}.get(adeg, math.sin(a))
            ca = {90: 0.0, -90: 0.0}.get(adeg, math.cos(a))
            gvec = (-G * sa, G * ca)
            tag = f"alpha={adeg:+d}deg"
        Pc = capillary_pressure(p)
        if sa > 0:
            H = Pc / (p["rho_w"] * G * sa)
            put(c, f"{tag} rise height", H * 1e3, "mm")
        tfull = washburn_t(p, p["L"], sa)
        put(c, f"{tag} t_full_wet", tfull, "s")
        # consistency of the numerical inverse
        CHECKS[f"{c} {tag} l(t_full)/L-1"] = washburn_l(p, tfull, sa) / p["L"] - 1
        b = strip_beam(p, p["L"], gvec=gvec)
        M0, r, conv, dop = solve_checked(b, steps=5)
        put(c, f"{tag} z_tip at full wet", r["z"] * 1e3, "mm")
        CHECKS[f"{c} {tag} full"] = dict(rel_change_on_halving=conv, rel_diff_DOP853=dop)
        b0 = strip_beam(p, 0.0, gvec=gvec)
        _, r0 = b0.solve(n=2048, steps=5)
        put(c, f"{tag} z_tip dry (t=0)", r0["z"] * 1e3, "mm")
        zmax, lmax = max_over_wetting(p, gvec=gvec)
        put(c, f"{tag} max z_tip over wetting", zmax * 1e3, "mm")
        res = {}
        for n in (1024, 2048):
            lstar = first_crossing(p, gap, gvec, n=n)
            res[n] = lstar
        lstar = res[2048]
        CHECKS[f"{c} {tag} l* halving rel"] = abs(res[1024] - res[2048]) / res[2048]
        put(c, f"{tag} wetted length at actuation", lstar * 1e3, "mm")
        put(c, f"{tag} t_actuation (gap 3 mm)", washburn_t(p, lstar, sa), "s")


def case6():
    c = "6_multisegment_tip_fed"
    psi = SEED["psi"]
    p = dict(SEED)
    p.update(L=21.94e-3, w=2.727e-3, h_t=95.04e-6, E_t=311.5e6, E_dry=191.1e6,
             E_wet=13.83e6, eps_max=0.006853, A_exp=1.0)
    gap, t_end = 1.086e-3, 390.32
    segs = [(22.94e-3, 3.210e-3), (19.28e-3, 3.388e-3), (p["L"], p["w"])]
    # cumulative times
    T = [0.0]
    C = []
    for j, (lj, wj) in enumerate(segs):
        Cj = sum(segs[i][0] * wj / segs[i][1] for i in range(j))
        C.append(Cj)
        T.append(T[-1] + (2 / psi) * (Cj * lj + lj * lj / 2))
    T_strip = T[2]
    C3 = C[2]

    def x_of_t(t):
        if t <= T_strip:
            return 0.0
        dt = t - T_strip
        # C x + x^2/2 = psi dt/2  (stable root)
        q = psi * dt / 2
        x = 2 * q / (C3 + math.sqrt(C3 * C3 + 2 * q))
        return min(x, p["L"])

    def t_of_x(x):
        return T_strip + (2 / psi) * (C3 * x + x * x / 2)

    kw, EIw, mw = props(p, 1.0)

    def ztip(x):  # dry straight from the clamp, wet arc of length x at the tip
        return (1 - math.cos(kw * x)) / kw

    put(c, "kappa_h_wet", kw, "1/m")
    put(c, "C_strip (sum l_i w_j/w_i)", C3 * 1e3, "mm")
    put(c, "t front reaches channel 2", T[1], "s")
    put(c, "t front reaches strip", T_strip, "s")
    put(c, "t strip fully wet", T[3], "s")
    xe = x_of_t(t_end)
    put(c, "wetted strip length at t_end", xe * 1e3, "mm")
    # beam check with the integrator (no loads)
    b = strip_beam(p, xe, feed="tip")
    _, r = b.solve(n=2048, steps=1)
    put(c, "z_tip at t_end", r["z"] * 1e3, "mm")
    CHECKS[f"{c} z_tip integrator vs closed form"] = abs(r["z"] - ztip(xe)) / ztip(xe)
    ts = np.linspace(0, t_end, 20001)
    zmax = max(ztip(x_of_t(t)) for t in ts)
    # travel is monotone in x while kappa x < pi
    put(c, "max z_tip over [0,t_end]", max(zmax, ztip(xe)) * 1e3, "mm")
    CHECKS[f"{c} kappa*x_end (<pi => monotone)"] = kw * xe
    if ztip(min(xe, p["L"])) >= gap:
        xs = math.acos(1 - kw * gap) / kw
        put(c, "wetted strip length at actuation", xs * 1e3, "mm")
        put(c, "t_actuation", t_of_x(xs), "s")
    else:
        put(c, "t_actuation", "never", "s")


def case7(p):
    c = "7_inertia"
    tau = p["rho_w"] * p["k"] / (p["mu"] * p["phi"])
    put(c, "tau = rho k/(mu phi)", tau, "s")
    L1 = 1e-3
    tw = L1 ** 2 / p["psi"]
    put(c, "L=1mm t_full_wet (Washburn)", tw, "s")
    put(c, "L=1mm tau/t_full", tau / tw, "-")
    lc = math.sqrt(p["psi"] * tau)
    put(c, "length scale sqrt(psi tau)", lc, "m")
    L0 = 1e-9 / lc

    def f(T, y):
        Lx, w, D = y
        return [w / Lx, (w / Lx) ** 2 + 0.5 - w, 1 - 2 * w]

    targets = [0.5e-3, 1e-3]
    res = {}
    for rtol, method in ((1e-11, "Radau"), (1e-13, "Radau"), (1e-13, "DOP853")):
        evs = []
        for lt in targets:
            e = (lambda T, y, Lt=lt / lc: y[0] - Lt)
            e.terminal = False
            evs.append(e)
        Tend = 1.2 * (targets[-1] / lc) ** 2
        sol = solve_ivp(f, (0, Tend), [L0, 0.0, -L0 * L0], method=method, rtol=rtol,
                        atol=[1e-14, 1e-14, 1e-12], events=evs, dense_output=False)
        res[(method, rtol)] = [(sol.t_events[i][0], sol.y_events[i][0][2]) for i in range(len(targets))]
    best = res[("Radau", 1e-13)]
    for i, lt in enumerate(targets):
        T, D = best[i]
        tW = lt ** 2 / p["psi"]
        delay = D * tau
        put(c, f"l={lt*1e3:g}mm t_Washburn", tW, "s")
        put(c, f"l={lt*1e3:g}mm t_inertial", T * tau, "s")
        put(c, f"l={lt*1e3:g}mm delay t_in - t_W", delay, "s")
        put(c, f"l={lt*1e3:g}mm delay/tau", D, "-")
        put(c, f"l={lt*1e3:g}mm relative delay", delay / tW, "-")
        put(c, f"l={lt*1e3:g}mm tau/t_W", tau / tW, "-")
        CHECKS[f"{c} l={lt*1e3:g}mm delay/tau by solver"] = {
            f"{m} rtol {r:g}": v[i][1] for (m, r), v in res.items()}
    # asymptotics for this (non-conservative) form: d(L^2)/dT -> 1 + 1/(2 L^2)
    for i, lt in enumerate(targets):
        T = (lt / lc) ** 2
        CHECKS[f"{c} l={lt*1e3:g}mm -0.5 ln(T) (late-time inertial push)"] = -0.5 * math.log(T)
    # sensitivity of the literal form to the initial length l0
    for l0 in (1e-10, 1e-8):
        sol = solve_ivp(f, (0, 1.2 * (targets[-1] / lc) ** 2), [l0 / lc, 0.0, -(l0 / lc) ** 2],
                        method="Radau", rtol=1e-13, atol=[1e-14, 1e-14, 1e-12],
                        events=[lambda T, y: y[0] - targets[-1] / lc])
        CHECKS[f"{c} literal form, l=1mm delay/tau with l0={l0:g} m"] = sol.y_events[0][0][2]

    # Conservative Bosanquet form (rho/phi) d(l u)/dt = P_c - mu l u/k (same tau):
    # d(LU)/dT = 1/2 - LU  =>  D = T - L^2 = 1 - exp(-T) - L0^2  -> 1 (delay = tau)
    def fb(T, y):
        Lx, w, D = y
        return [w / Lx, 0.5 - w, 1 - 2 * w]
    for lt in targets:
        sol = solve_ivp(fb, (0, 1.2 * (targets[-1] / lc) ** 2), [L0, 0.0, -L0 * L0],
                        method="Radau", rtol=1e-13, atol=[1e-14, 1e-14, 1e-12],
                        events=[lambda T, y, Lt=lt / lc: y[0] - Lt])
        T, D = sol.t_events[0][0], sol.y_events[0][0][2]
        tW = lt ** 2 / p["psi"]
        put(c, f"Bosanquet d(lu)/dt form l={lt*1e3:g}mm delay/tau", D, "-")
        put(c, f"Bosanquet d(lu)/dt form l={lt*1e3:g}mm relative delay", D * tau / tW, "-")
        CHECKS[f"{c} Bosanquet l={lt*1e3:g}mm analytic delay/tau"] = 1 - math.exp(-T) - L0 * L0


# ----------------------------------------------------------------------------
def fmt(v):
    if isinstance(v, str):
        return v
    if v == 0:
        return "0"
    if abs(v) >= 1e-3 and abs(v) < 1e6:
        return f"{v:.8g}"
    return f"{v:.7e}"


def main():
    p = dict(SEED)
    case1(p)
    case2(p)
    case3(p)
    case4(p)
    case5(p)
    case6()
    case7(p)
    w1 = max(len(c) for c in R)
    w2 = max(len(q) for c in R for q in R[c])
    print(f"{'case':<{w1}}  {'quantity':<{w2}}  {'value':>16}  unit")
    print("-" * (w1 + w2 + 30))
    for c, d in R.items():
        for q, v in d.items():
            print(f"{c:<{w1}}  {q:<{w2}}  {fmt(v):>16}  {UNITS[(c, q)]}")
    print()
    print("convergence / consistency checks:")
    for k, v in CHECKS.items():
        if isinstance(v, dict):
            v = ", ".join(f"{a}={fmt(b)}" for a, b in v.items())
        else:
            v = fmt(v)
        print(f"  {k}: {v}")
    out = {c: {q: {"value": v, "unit": UNITS[(c, q)]} for q, v in d.items()} for c, d in R.items()}
    out["_checks"] = CHECKS
    with open(os.path.join(HERE, "statics.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    print(f"\nwrote {os.path.join(HERE, 'statics.json')}")


if __name__ == "__main__":
    main()

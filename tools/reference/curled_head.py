#!/usr/bin/env python3
"""Independent reference: the liquid's hydrostatic head taken on the CURLED (deformed) strip.

Issue 19, item 1.  Written from the physics below with numpy + scipy; the elastica
(class Beam, props, SEED) is reused from statics.py in this folder, which is itself
independent of the Rust source.  SI inside; the table and JSON give mm, s, rad.

Model
-----
Seed strip (statics.SEED): L = 20 mm, w = 4 mm, Whatman 41 (220 um, E_dry 286 MPa,
E_wet 20 MPa, phi 0.75, psi = 8.344 mm^2/s, k = 2e-12 m^2), Scotch tape 58 um
(300 MPa), water (rho 998.2 kg/m^3, mu 1.002 mPa s).  P_c = psi phi mu/(2k) = 1567.6 Pa.

Shape (quasi-static, exact inextensible elastica under its own weight, dead load):
at wetted length l the strip is two uniform pieces, the wet piece (a = 1) with
kappa_h (Timoshenko, curling toward the tape), EI_wet and the wet mass per length
(paper + tape + water in the pores), the dry piece with kappa_h = 0, EI_dry, m_dry.
Clamp feed: wet on s in [0, l]; tip feed: wet on s in [L - l, L].
    theta' = kappa_h(s) + M/EI(s),  x' = cos theta,  z' = sin theta,
    M' = -cos(theta) Vz + sin(theta) Vx,  M(L) = 0,  V(s) = int_s^L q ds',
x along the clamp tangent, z the travel toward the tape, theta(0) = x(0) = z(0) = 0.
Solved by shooting on M(0) (Newton, RK4 with n steps aligned with the front); the
branch is the one connected to the unloaded strip (continuation in the load scale
at l = 0, then in l).  Weight per length q = m(s) g_vec, with (docs/model.md,
"Orientation"; alpha = the strip's incline, the tip's rise above the clamp):
    toward-tape    g_vec = g (-sin a, +cos a)   elevation = x sin a - z cos a
    away-from-tape g_vec = g (-sin a, -cos a)   elevation = x sin a + z cos a
    none           g_vec = g (-sin a, 0)        elevation = x sin a
(g_vec = -g grad(elevation) in the strip's (x, z) plane, so both are one choice.)

Flow (sharp front, Darcy from the feed point to the front, both on the CURRENT shape):
    phi dl/dt = (k/mu) (P_c - rho g H(l)) / l
    t(l) = int_0^l phi mu l' / (k (P_c - rho g H(l'))) dl'
H(l) = elevation(front) - elevation(feed point) on the shape at wetted length l:
    clamp feed:           front s = l,     feed s = 0 (elevation 0)
    tip feed (moving):    front s = L - l, feed = the tip s = L of the current shape
    tip feed (resting):   front s = L - l, feed = the tip's undeformed position (x = L,
                          z = 0), elevation L sin a; alternative reading of the inlet
    tip feed (sag rest):  as resting, but the reservoir at the dry strip's sagged tip
                          (the shape at l = 0); a second alternative, for information
    undeformed:           H = l sin a (clamp), -l sin a (tip); 0 on a level strip
                          (then t = l^2/psi, and the incline case has the closed form
                          statics.washburn_t, used as a check of the quadrature)
Since l(t) is monotone (P_c - rho g H > 0 everywhere here, checked), the events in
time are the events in l:
    actuation(gap) = t(l*), l* the smallest l with z_tip(l) = gap (z_tip the mid-plane
      tip travel from the flat unloaded clamp tangent), theta_tip(l*) reported with it;
    full wetting = t(L);  max tip travel = max over l in [0, L] of z_tip(l) (does not
      depend on the head, only on l).

Numerics and checks (_checks in the JSON)
-----------------------------------------
t(l_end) by Gauss-Legendre quadrature on [0, l_end] with the elastica solved at each
node (the integrand is smooth in l), N = 24 and N = 48 nodes, and scipy.integrate.quad
(adaptive, epsrel 1e-13) as a third; the elastica with RK4 n = 1024 steps (reported)
against n = 512 for the whole case (l*, times), and DOP853 (rtol 1e-13) at l* and L.
l* by brentq to 1e-16 m after a scan of 81 points in l.  Undeformed-head times against
their closed forms.
"""
import json
import math
import os
import sys
import time

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import statics as S  # noqa: E402

G = S.G
P = dict(S.SEED)
PC = S.capillary_pressure(P)
RHO = P["rho_w"]
GAPS = (1e-3, 3e-3)

CASES = [
    # key, gravity, alpha_deg, feed
    ("level_toward-tape_clamp", "toward-tape", 0.0, "clamp"),
    ("level_toward-tape_tip", "toward-tape", 0.0, "tip"),
    ("level_away-from-tape_clamp", "away-from-tape", 0.0, "clamp"),
    ("level_away-from-tape_tip", "away-from-tape", 0.0, "tip"),
    ("incline+30_toward-tape_clamp", "toward-tape", 30.0, "clamp"),
    ("incline-30_toward-tape_clamp", "toward-tape", -30.0, "clamp"),
    ("incline+60_none_clamp", "none", 60.0, "clamp"),
    # statics.py case 5's orientations (tests/cli/regression.rs, orientation_counts_the_weight_once)
    ("incline+90_toward-tape_clamp", "toward-tape", 90.0, "clamp"),
    ("incline+60_toward-tape_clamp", "toward-tape", 60.0, "clamp"),
    ("incline-90_toward-tape_clamp", "toward-tape", -90.0, "clamp"),
]


class Case:
    def __init__(self, gravity, adeg, feed, n=1024):
        a = math.radians(adeg)
        self.sa, self.ca = math.sin(a), math.cos(a)
        if adeg == 0.0:
            self.sa, self.ca = 0.0, 1.0
        self.gravity, self.feed, self.n = gravity, feed, n
        sgn = {"toward-tape": 1.0, "away-from-tape": -1.0, "none": 0.0}[gravity]
        self.zc = sgn  # elevation = x sa - sgn z ca
        self.gvec = (-G * self.sa, sgn * G * self.ca)
        self.L = P["L"]
        self.cache = {}
        # continuation grid in l (branch connected to the unloaded strip)
        self.grid = np.linspace(0.0, self.L, 81)
        b = S.strip_beam(P, 0.0, gvec=self.gvec, feed=feed)
        M0, _ = b.solve(n=n, steps=5)
        self.M0s = []
        for l in self.grid:
            r = self.shape(float(l), guess=M0)
            M0 = r["M0"]
            self.M0s.append(M0)
        self.M0s = np.array(self.M0s)

    def elev(self, x, z):
        return x * self.sa - self.zc * z * self.ca

    def shape(self, l, guess=None, integ=None):
        key = (l, integ)
        if key in self.cache:
            return self.cache[key]
        L = self.L
        b = S.strip_beam(P, l, gvec=self.gvec, feed=self.feed)
        if guess is None:
            guess = float(np.interp(l, self.grid, self.M0s))
        if integ == "dop":
            M0, r = b.newton(guess, integ=lambda M: b.integrate_dop(M))
            r = dict(r)
            # front position: integrate again to the front only (first segment end)
            r["at"] = None
        else:
            b.set_scale(1.0)
            M0, r = b.newton(guess, n=self.n)
        xt, zt = r["x"], r["z"]
        if r.get("at") is None:
            xf = zf = float("nan")
        elif 0.0 < l < L:
            xf, zf, _ = list(r["at"].values())[0]
        elif self.feed == "clamp":
            xf, zf = (0.0, 0.0) if l == 0.0 else (xt, zt)
        else:
            xf, zf = (xt, zt) if l == 0.0 else (0.0, 0.0)
        out = dict(M0=M0, z=zt, x=xt, theta=r["theta"], xf=xf, zf=zf, minDM=r.get("minDM"))
        self.cache[key] = out
        return out

    # heads ------------------------------------------------------------------
    def heads(self, l):
        """dict reading -> H(l)."""
        sh = self.shape(l)
        ef = self.elev(sh["xf"], sh["zf"])
        if self.feed == "clamp":
            return {"deformed": ef, "undeformed": l * self.sa}
        et = self.elev(sh["x"], sh["z"])
        sag = self.rest_tip_elev()
        return {"deformed": ef - et,                 # reservoir moves with the tip
                "resting": ef - self.L * self.sa,    # reservoir at the flat tip
                "sag_rest": ef - sag,                # reservoir at the dry sagged tip
                "undeformed": -l * self.sa}

    def rest_tip_elev(self):
        sh = self.shape(0.0)
        return self.elev(sh["x"], sh["z"])

    def readings(self):
        return list(self.heads(0.5 * self.L).keys())

    def integrand(self, l, reading):
        H = self.heads(l)[reading]
        return P["phi"] * P["mu"] * l / (P["k"] * (PC - RHO * G * H))

    def t_gl(self, lend, reading, N):
        xg, wg = np.polynomial.legendre.leggauss(N)
        ls = 0.5 * lend * (xg + 1.0)
        return 0.5 * lend * sum(w * self.integrand(float(l), reading) for l, w in zip(ls, wg))

    def t_gl_k(self, lend, reading, N, scale):
        """t with the permeability scaled by `scale` at fixed psi: P_c scales by 1/scale, so
        the integrand is phi mu l / (k P_c - scale k rho g H)."""
        xg, wg = np.polynomial.legendre.leggauss(N)
        ls = 0.5 * lend * (xg + 1.0)
        k = P["k"]
        f = lambda l: P["phi"] * P["mu"] * l / (k * PC - scale * k * RHO * G * self.heads(l)[reading])
        return 0.5 * lend * sum(w * f(float(l)) for l, w in zip(ls, wg))

    def t_quad(self, lend, reading):
        v, err = quad(lambda l: self.integrand(l, reading), 0.0, lend, epsabs=0.0,
                      epsrel=1e-13, limit=200)
        return v

    # events -----------------------------------------------------------------
    def first_crossing(self, gap):
        zs = [self.shape(float(l))["z"] for l in self.grid]
        for i in range(1, len(self.grid)):
            if zs[i] >= gap:
                return brentq(lambda l: self.shape(l)["z"] - gap, float(self.grid[i - 1]),
                              float(self.grid[i]), xtol=1e-16, rtol=1e-15)
        return None

    def max_travel(self):
        zs = [self.shape(float(l))["z"] for l in self.grid]
        i = int(np.argmax(zs))
        if i == len(self.grid) - 1:
            return zs[i], self.L
        r = minimize_scalar(lambda l: -self.shape(l)["z"],
                            bounds=(float(self.grid[max(i - 1, 0)]), float(self.grid[i + 1])),
                            method="bounded", options=dict(xatol=1e-12))
        return -r.fun, r.x


def run_case(gravity, adeg, feed, n, full=True):
    c = Case(gravity, adeg, feed, n=n)
    res = {"events": {}}
    ends = {}
    for gap in GAPS:
        ends[f"actuation_{gap*1e3:g}mm"] = c.first_crossing(gap)
    ends["full_wetting"] = c.L
    for name, lend in ends.items():
        ev = {"l": lend}
        if lend is not None:
            sh = c.shape(lend)
            ev["theta_tip"] = sh["theta"]
            ev["z_tip"] = sh["z"]
            for rd in c.readings():
                ev[f"t48_{rd}"] = c.t_gl(lend, rd, 48)
                if full:
                    ev[f"t24_{rd}"] = c.t_gl(lend, rd, 24)
                    ev[f"tquad_{rd}"] = c.t_quad(lend, rd)
            ev["H_end"] = c.heads(lend)
        res["events"][name] = ev
    res["zmax"], res["l_zmax"] = c.max_travel()
    res["z_dry"] = c.shape(0.0)["z"]
    # positivity of the drive, stability of the shapes along the way
    drive = []
    mindm = []
    for l in c.grid:
        for rd in c.readings():
            drive.append(PC - RHO * G * c.heads(float(l))[rd])
        mindm.append(c.shape(float(l))["minDM"])
    res["min_drive_over_Pc"] = min(drive) / PC
    res["min_jacobi"] = min(mindm)
    if full:
        dop = {}
        for name, ev in res["events"].items():
            if ev["l"] is None:
                continue
            sd = c.shape(ev["l"], integ="dop")
            sr = c.shape(ev["l"])
            dop[name] = max(abs(sd["z"] - sr["z"]) / abs(sr["z"]),
                            abs(sd["theta"] - sr["theta"]) / abs(sr["theta"]))
        res["dop_rel"] = dop
        res["undeformed_closed_form"] = {}
        for name, ev in res["events"].items():
            if ev["l"] is None:
                continue
            sgn = 1.0 if feed == "clamp" else -1.0
            tcf = S.washburn_t(P, ev["l"], sgn * c.sa)
            res["undeformed_closed_form"][name] = ev["t48_undeformed"] / tcf - 1.0
    res["n_shapes"] = len(c.cache)
    return res


def main():
    t0 = time.time()
    R, U, CHECKS = {}, {}, {}

    def put(case, q, v, unit):
        R.setdefault(case, {})[q] = {"value": v, "unit": unit}

    for key, gravity, adeg, feed in CASES:
        tc = time.time()
        r = run_case(gravity, adeg, feed, n=1024, full=True)
        rh = run_case(gravity, adeg, feed, n=512, full=False)
        ck = {}
        put(key, "gravity", gravity, "-")
        put(key, "incline_alpha", adeg, "deg")
        put(key, "feed", feed, "-")
        put(key, "z_tip_dry_at_rest (l=0)", r["z_dry"] * 1e3, "mm")
        put(key, "max_tip_travel_over_wetting", r["zmax"] * 1e3, "mm")
        put(key, "wetted_length_at_max_travel", r["l_zmax"] * 1e3, "mm")
        readings = ["deformed"] + (["resting", "sag_rest"] if feed == "tip" else []) + ["undeformed"]
        label = {"deformed": "head on deformed strip" + (" (reservoir moves with the tip)" if feed == "tip" else ""),
                 "resting": "head on deformed strip, reservoir at the tip's undeformed position",
                 "sag_rest": "head on deformed strip, reservoir at the dry sagged tip",
                 "undeformed": "head on undeformed strip"}
        worst = {"GL24_vs_GL48": 0.0, "quad_vs_GL48": 0.0, "n512_vs_n1024": 0.0}
        for name, ev in r["events"].items():
            evh = rh["events"][name]
            if ev["l"] is None:
                put(key, f"{name} time", None, "s")
                continue
            if name != "full_wetting":
                put(key, f"{name} wetted length", ev["l"] * 1e3, "mm")
                put(key, f"{name} theta_tip", ev["theta_tip"], "rad")
                ck[f"{name} l* rel change n=512 vs 1024"] = abs(evh["l"] - ev["l"]) / ev["l"]
            else:
                put(key, "full_wetting z_tip", ev["z_tip"] * 1e3, "mm")
                put(key, "full_wetting theta_tip", ev["theta_tip"], "rad")
            for rd in readings:
                t = ev[f"t48_{rd}"]
                put(key, f"{name} time [{label[rd]}]", t, "s")
                put(key, f"{name} head H at the event [{label[rd]}]", ev["H_end"][rd] * 1e3, "mm")
                e1 = abs(ev[f"t24_{rd}"] - t) / t
                e2 = abs(ev[f"tquad_{rd}"] - t) / t
                e3 = abs(evh[f"t48_{rd}"] - t) / t
                worst["GL24_vs_GL48"] = max(worst["GL24_vs_GL48"], e1)
                worst["quad_vs_GL48"] = max(worst["quad_vs_GL48"], e2)
                worst["n512_vs_n1024"] = max(worst["n512_vs_n1024"], e3)
            td, tu = ev["t48_deformed"], ev["t48_undeformed"]
            put(key, f"{name} deformed/undeformed - 1", td / tu - 1.0, "-")
            if feed == "tip":
                put(key, f"{name} resting/undeformed - 1", ev["t48_resting"] / tu - 1.0, "-")
        ck["max rel diff of reported times"] = worst
        ck["DOP853 rtol 1e-13 vs RK4 n=1024 (z_tip, theta_tip) at events"] = r["dop_rel"]
        ck["undeformed head: GL48 vs closed form - 1"] = r["undeformed_closed_form"]
        ck["min over l of (P_c - rho g H)/P_c (>0: front never stalls)"] = r["min_drive_over_Pc"]
        ck["min over l, s of Jacobi field dM(s)/dM0 (>0: stable shapes)"] = r["min_jacobi"]
        ck["max tip travel rel change n=512 vs 1024"] = abs(rh["zmax"] - r["zmax"]) / r["zmax"]
        ck["elastica solves"] = r["n_shapes"]
        ck["cpu s (both resolutions)"] = time.time() - tc
        CHECKS[key] = ck
        print(f"[{key}] done in {time.time() - tc:.1f} s", flush=True)

    # comparison with the verifier's numbers quoted in issue 19
    ver = {}
    tt = R["level_toward-tape_tip"]
    tcl = R["level_toward-tape_clamp"]
    lab_d = "head on deformed strip (reservoir moves with the tip)"
    lab_r = "head on deformed strip, reservoir at the tip's undeformed position"
    lab_s = "head on deformed strip, reservoir at the dry sagged tip"
    ver["tip-fed level toward-tape actuation 3 mm"] = {
        "verifier": 16.170, "bmac_undeformed": 16.019,
        "this_reservoir_moves_with_tip": tt[f"actuation_3mm time [{lab_d}]"]["value"],
        "this_reservoir_at_flat_rest_tip": tt[f"actuation_3mm time [{lab_r}]"]["value"],
        "this_reservoir_at_sagged_rest_tip": tt[f"actuation_3mm time [{lab_s}]"]["value"],
        "this_undeformed": tt["actuation_3mm time [head on undeformed strip]"]["value"]}
    ver["clamp-fed level toward-tape full wetting"] = {
        "verifier": 46.67, "bmac_undeformed": 47.94,
        "this_deformed": tcl["full_wetting time [head on deformed strip]"]["value"],
        "this_undeformed": tcl["full_wetting time [head on undeformed strip]"]["value"]}
    R["_verifier_comparison"] = ver

    # the dependence on the permeability k at fixed psi (issue 19 item 2), clamp-fed, tape face
    # down, at +30 deg and level: S = d ln t / d ln k by a central difference of step 1e-3, and
    # halving / doubling k
    ksens_all = {}
    for key, adeg in [("incline+30_toward-tape_clamp", 30.0), ("level_toward-tape_clamp", 0.0)]:
        ck = Case("toward-tape", adeg, "clamp", n=1024)
        ksens = {}
        for name, lend in [("actuation_3mm", ck.first_crossing(3e-3)), ("full_wetting", ck.L)]:
            up, down = math.exp(1e-3), math.exp(-1e-3)
            t = {sc: ck.t_gl_k(lend, "deformed", 48, sc) for sc in (1.0, up, down, 0.5, 2.0)}
            ksens[name] = {
                "time_s": t[1.0],
                "dlnt_dlnk": (math.log(t[up]) - math.log(t[down])) / 2e-3,
                "halved_k_rel_change": t[0.5] / t[1.0] - 1.0,
                "doubled_k_rel_change": t[2.0] / t[1.0] - 1.0,
            }
        ksens_all[key] = ksens
    R["_k_sensitivity"] = ksens_all

    R["_model"] = {
        "parameters_SI": P,
        "P_c_Pa": PC,
        "kappa_h_wet_1_per_m": S.props(P, 1.0)[0],
        "EI_wet_Nm2": S.props(P, 1.0)[1], "EI_dry_Nm2": S.props(P, 0.0)[1],
        "m_wet_kg_per_m": S.props(P, 1.0)[2], "m_dry_kg_per_m": S.props(P, 0.0)[2],
        "g": G,
        "shape": "exact inextensible elastica under its own weight at each wetted length l "
                 "(wet piece: kappa_h, EI_wet, m_wet incl. pore water; dry piece: 0, EI_dry, m_dry); "
                 "quasi-static; clamp feed wets [0,l], tip feed wets [L-l,L]",
        "gravity": "toward-tape: g(-sin a,+cos a), elevation x sin a - z cos a; away-from-tape: "
                   "g(-sin a,-cos a), elevation x sin a + z cos a; none: g(-sin a,0), elevation x sin a",
        "flow": "phi dl/dt = (k/mu)(P_c - rho g H(l))/l; t(l) = int_0^l phi mu l'/(k(P_c - rho g H(l'))) dl'",
        "head": "H = elevation(front) - elevation(feed) on the current shape at wetted length l; "
                "clamp feed: front s=l, feed s=0; tip feed: front s=L-l, feed = current tip "
                "(alternatives: the tip's undeformed position x=L,z=0; the dry sagged tip); "
                "undeformed: H = l sin a (clamp), -l sin a (tip)",
        "events": "actuation(gap) = t(l*), l* smallest l with z_tip(l) = gap (mid-plane, from the "
                  "flat unloaded clamp tangent); full wetting t(L); max tip travel over l in [0,L]",
        "numerics": "Gauss-Legendre 48 nodes (checked against 24 and scipy quad epsrel 1e-13), "
                    "elastica RK4 n=1024 (checked against n=512 and DOP853 rtol 1e-13), brentq 1e-16 m",
    }
    R["_checks"] = CHECKS
    R["_runtime_s"] = time.time() - t0

    # table
    print()
    for key, d in R.items():
        if key.startswith("_"):
            continue
        print(key)
        for q, v in d.items():
            val = v["value"]
            if isinstance(val, float):
                s = f"{val:.10g}"
            else:
                s = str(val)
            print(f"   {q:<100s} {s:>18s} {v['unit']}")
    print("\nverifier comparison:")
    for k, v in ver.items():
        print(" ", k, json.dumps(v))
    print("\nchecks:")
    for k, v in CHECKS.items():
        print(" ", k)
        for q, x in v.items():
            print("     ", q, ":", x)
    with open(os.path.join(HERE, "curled_head.json"), "w") as fh:
        json.dump(R, fh, indent=1)
    print(f"\nwrote curled_head.json; runtime {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()

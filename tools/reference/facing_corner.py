#!/usr/bin/env python3
"""Independent reference for the valve's closing point: the facing corner of the strip's tip.

Built from the geometry alone (numpy + scipy), not from the Rust source.

The gap is the clearance, at rest, between the pad and the strip's facing surface (the face
toward the pad: the tape's free face, since the wet strip curls toward the tape). The strip is
a laminate of thickness h = h_paper + h_tape about its mid-plane; at rest (flat, no load) the
facing surface lies at z = +h/2 and the pad's near face at z = h/2 + gap. The valve closes when
the tip's corner on the facing surface reaches the pad.

Geometry. The mid-plane is an inextensible curve from the clamp (x = z = 0, theta = 0):
    x(s) = int_0^s cos theta,   z(s) = int_0^s sin theta,
with theta(s) = int_0^s kappa, the wet part at the stress-free curvature kappa_h of the wet
bilayer and the dry part straight (no load, so no other curvature):
    fed at the clamp:  wet on [0, l]:      theta(s) = kappa_h min(s, l)
    fed at the tip:    wet on [L - l, L]:  theta(s) = kappa_h max(0, s - (L - l))
The tip's end face is the segment normal to the tangent at s = L; its corner on the facing side
is at  mid(L) + (h/2) (-sin theta_L, cos theta_L),  so its travel from rest is
    z_corner = z(L) + (h/2) cos theta_L - h/2.
Here x(L), z(L) are integrated numerically (scipy quad, the wetting front as a breakpoint),
not from a closed form.

kappa_h from Timoshenko's bimetal formula (as in statics.py) for the seed strip: Whatman 41
(h_p = 220 um, E_wet = 20 MPa, eps_max = 0.008 at full wetting) on Scotch Magic tape
(h_t = 58 um, E_t = 300 MPa):
    kappa_h = 6 eps (1+m)^2 / (h [3(1+m)^2 + (1+mn)(m^2 + 1/(mn))]),  m = h_p/h_t, n = E_p/E_t.

Front: a level strip of one paper, no delay channel, no inlet head: l(t) = sqrt(psi t) up to
L, psi = 8.344 mm^2/s (water on Whatman 41), so an event at wetted length l is at t = l^2/psi.

Events, for each feed side and gap (0.5, 1, 3 mm): the corner's travel is sampled at 4001
wetted lengths on [0, L]; the first crossing of the gap is bracketed between the first sample
at or above it and the one before, and solved by brentq (xtol 1e-16 m, rtol 1e-15); the largest travel is
the best sample refined by a bounded scalar minimisation between its neighbours. The same is
done with h = 0 (the mid-plane) for comparison.

Sizing (the root of tests/cli/sweep_sizing.rs): the seed strip shortened to 15 mm, fed at the
clamp, its tape thickness t varied (kappa_h and h = h_p + t both change): the t at which the
corner's largest travel over the wetting is 3.416051788467889 mm, by brentq on [100, 140] um
(the mid-plane's root, the issue's 118.482077 um, for comparison). Writes facing_corner.json
next to itself.
"""
import json
import math
import os

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

L = 20e-3
H_PAPER = 220e-6
H_TAPE = 58e-6
E_WET = 20e6
E_TAPE = 300e6
EPS_MAX = 0.008
PSI = 8.344e-6
GAPS_MM = [0.5, 1.0, 3.0]
SAMPLES = 4001


def timoshenko_kappa(h_tape=H_TAPE):
    m = H_PAPER / h_tape
    n = E_WET / E_TAPE
    h = H_PAPER + h_tape
    return 6.0 * EPS_MAX * (1 + m) ** 2 / (h * (3 * (1 + m) ** 2 + (1 + m * n) * (m * m + 1 / (m * n))))


KAPPA = timoshenko_kappa()
H = H_PAPER + H_TAPE


def theta(s, l, feed):
    if feed == "clamp":
        return KAPPA * min(s, l)
    return KAPPA * max(0.0, s - (L - l))


def tip(l, feed):
    """Mid-plane tip (x, z, theta) at wetted length l, by quadrature."""
    front = l if feed == "clamp" else L - l
    points = [front] if 0.0 < front < L else None
    opts = dict(epsabs=0.0, epsrel=1e-12, limit=200, points=points)
    x = quad(lambda s: math.cos(theta(s, l, feed)), 0.0, L, **opts)[0]
    z = quad(lambda s: math.sin(theta(s, l, feed)), 0.0, L, **opts)[0]
    return x, z, theta(L, l, feed)


def travel(l, feed, h):
    """Travel from rest of the tip's corner on the facing side of a laminate h thick."""
    _, z, th = tip(l, feed)
    return z + 0.5 * h * math.cos(th) - 0.5 * h


def events(feed, gap, h):
    ls = np.linspace(0.0, L, SAMPLES)
    zs = np.array([travel(l, feed, h) for l in ls])
    crossing = None
    above = np.nonzero(zs >= gap)[0]
    if above.size:
        k = above[0]
        crossing = 0.0 if k == 0 else brentq(lambda l: travel(l, feed, h) - gap, ls[k - 1], ls[k], xtol=1e-16, rtol=1e-15)
    k = int(np.argmax(zs))
    best_l, best = ls[k], zs[k]
    if 0 < k < SAMPLES - 1:
        r = minimize_scalar(lambda l: -travel(l, feed, h), bounds=(ls[k - 1], ls[k + 1]), method="bounded",
                            options=dict(xatol=1e-13))
        if -r.fun > best:
            best_l, best = r.x, -r.fun
    return crossing, best_l, best


def clamp_corner_max(length, kappa, h):
    """Largest corner travel of a clamp-fed strip over its wetting, by sampling and bounded
    refinement (the same geometry, integrated by quadrature)."""
    def corner(l):
        opts = dict(epsabs=0.0, epsrel=1e-12, limit=200, points=[l] if 0.0 < l < length else None)
        z = quad(lambda s: math.sin(kappa * min(s, l)), 0.0, length, **opts)[0]
        return z + 0.5 * h * math.cos(kappa * l) - 0.5 * h
    ls = np.linspace(0.0, length, 801)
    zs = np.array([corner(l) for l in ls])
    k = int(np.argmax(zs))
    if k == len(ls) - 1:
        return zs[k]
    r = minimize_scalar(lambda l: -corner(l), bounds=(ls[max(k - 1, 0)], ls[k + 1]), method="bounded",
                        options=dict(xatol=1e-14))
    return max(zs[k], -r.fun)


def tape_for_travel(target, length, with_thickness):
    def excess(t_um):
        t = t_um * 1e-6
        h = (H_PAPER + t) if with_thickness else 0.0
        return clamp_corner_max(length, timoshenko_kappa(t), h) - target
    return brentq(excess, 100.0, 140.0, xtol=1e-10, rtol=1e-14)


def main():
    cases = []
    for feed in ["clamp", "tip"]:
        for gap_mm in GAPS_MM:
            gap = gap_mm * 1e-3
            c, lmax, zmax = events(feed, gap, H)
            cm, lmax_m, zmax_m = events(feed, gap, 0.0)
            th_act = theta(L, c, feed) if c is not None else None
            cases.append({
                "feed": feed,
                "gap_mm": gap_mm,
                "actuation_wetted_mm": None if c is None else c * 1e3,
                "actuation_time_s": None if c is None else c * c / PSI,
                "tip_angle_at_actuation_rad": th_act,
                "tip_travel_max_mm": zmax * 1e3,
                "tip_travel_max_wetted_mm": lmax * 1e3,
                "midplane_actuation_time_s": None if cm is None else cm * cm / PSI,
                "midplane_travel_max_mm": zmax_m * 1e3,
            })
    out = {
        "_model": {
            "L_m": L, "h_paper_m": H_PAPER, "h_tape_m": H_TAPE, "h_m": H, "E_wet_Pa": E_WET,
            "E_tape_Pa": E_TAPE, "eps_max": EPS_MAX, "psi_m2_s": PSI, "kappa_h_1_m": KAPPA,
            "reading": "gap = clearance at rest between the pad and the facing surface (z = h/2 on the flat "
                       "strip); travel of the tip's corner on that surface, z(L) + (h/2) cos theta_L - h/2; "
                       "t = l^2/psi",
        },
        "cases": cases,
        "tape_sizing": {
            "strip_length_mm": 15.0,
            "target_travel_mm": 3.416051788467889,
            "tape_thickness_um": tape_for_travel(3.416051788467889e-3, 15e-3, True),
            "midplane_tape_thickness_um": tape_for_travel(3.416051788467889e-3, 15e-3, False),
        },
    }
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "facing_corner.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
    print(f"kappa_h = {KAPPA!r} 1/m, h = {H * 1e6:.1f} um")
    print("tape sizing:", out["tape_sizing"])
    print("feed  gap   t_act corner (s)   t_act mid (s)   max corner (mm)   max mid (mm)")
    for c in cases:
        print(f"{c['feed']:5} {c['gap_mm']:4}  {c['actuation_time_s']!s:18} {c['midplane_actuation_time_s']!s:16} "
              f"{c['tip_travel_max_mm']:.9f}      {c['midplane_travel_max_mm']:.9f}")


if __name__ == "__main__":
    main()

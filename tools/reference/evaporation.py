#!/usr/bin/env python3
"""Independent reference: Lucas-Washburn fronts with evaporation, and a finite sample.

Issue 23, items 1 and 2.  Written from the physics below with numpy + scipy, without the Rust
source.  SI throughout; writes evaporation.json next to this file (inputs and results).

Model
-----
A path of paper segments (length L_i, width w_i, thickness h_i, porosity phi_i, permeability
k_i, capillary pressure P_c,i, incline alpha_i, exposed faces n_i), fluid viscosity mu and
density rho, inlet head P_in, evaporation e (liquid volume per exposed area and time).  Behind
a sharp front at s the paper is saturated; each wet length dx loses q_i dx per unit time,
q_i = e n_i w_i, so the volume flux falls along the path, dQ/dx = -q(x), and Darcy gives
    dp/dx = -r(x) Q(x) - rho g sin(alpha(x)),   r = mu/(k w h).
The liquid at the inlet is at P_in, just behind the front at -P_c of the front's paper.  For a
trial front flux Q_f, Q(x) = Q_f + int_x^s q, and p(0) - p(s) = int_0^s (r Q + rho g sin a) dx
must equal P_in + P_c: linear in Q_f, so two evaluations of the integral (scipy quad, piece by
piece) give Q_f(s).  The front moves at ds/dt = Q_f(s)/(phi_j w_j h_j), so
    t(s) = int_0^s phi A / Q_f ds'   (regular at s = 0, where Q_f is infinite),
and the evaporated volume is V_e(s) = int_0^s C(s') dt/ds' ds', C(s) = int_0^s q.  Both are
quad integrals in s (epsrel 1e-13).  A stall is the root of Q_f(s) = 0 (brentq).  A sample of
volume V runs out when pore(s) + V_e(s) = V (brentq); if the path is full before, at
t_full + (V - pore(L) - V_e(L)) / C(L).

Uniform strip, one face: ds/dt = psi/(2s) - e s/(2 phi h), whose closed form
s^2 = (psi phi h / e)(1 - exp(-e t/(phi h))) is checked against the quad route here.
"""
import json
import math
import os

from scipy.integrate import quad
from scipy.optimize import brentq

G = 9.80665


def seg(length, width, thickness, porosity, permeability, pc, incline_deg=0.0, faces=1.0):
    return dict(length=length, width=width, thickness=thickness, porosity=porosity,
                permeability=permeability, capillary_pressure=pc, incline_deg=incline_deg,
                faces=faces)


class Path:
    def __init__(self, segments, mu, rho, e, p_in=0.0):
        self.segs, self.mu, self.rho, self.e, self.p_in = segments, mu, rho, e, p_in
        self.starts = [0.0]
        for s in segments:
            self.starts.append(self.starts[-1] + s["length"])
        self.length = self.starts[-1]

    def index(self, s):
        for i in range(len(self.segs)):
            if s <= self.starts[i + 1] or i == len(self.segs) - 1:
                return i

    def q(self, i):
        sg = self.segs[i]
        return self.e * sg["faces"] * sg["width"]

    def r(self, i):
        sg = self.segs[i]
        return self.mu / (sg["permeability"] * sg["width"] * sg["thickness"])

    def wet(self, s):
        """(segment index, start, end) of the wet pieces for a front at s."""
        out = []
        for i in range(len(self.segs)):
            a, b = self.starts[i], min(self.starts[i + 1], s)
            if b > a:
                out.append((i, a, b))
        return out

    def evaporating(self, s):
        return sum(self.q(i) * (b - a) for i, a, b in self.wet(s))

    def front_flux(self, s):
        pieces = self.wet(s)
        total = self.evaporating(s)

        def downstream(x):  # sinks between x and the front
            acc = 0.0
            for i, a, b in pieces:
                lo = max(a, x)
                if b > lo:
                    acc += self.q(i) * (b - lo)
            return acc

        def drop(qf):  # int (r Q + rho g sin a) dx
            acc = 0.0
            for i, a, b in pieces:
                sina = math.sin(math.radians(self.segs[i]["incline_deg"]))
                val, _ = quad(lambda x: self.r(i) * (qf + downstream(x)) + self.rho * G * sina, a, b,
                              epsabs=0.0, epsrel=2e-14, limit=200)
                acc += val
            return acc

        pc = self.segs[self.index(s)]["capillary_pressure"]
        d0, d1 = drop(0.0), drop(1.0)
        del total
        return (self.p_in + pc - d0) / (d1 - d0)

    def storage(self, s):
        sg = self.segs[self.index(s)]
        return sg["porosity"] * sg["width"] * sg["thickness"]

    def dtds(self, s):
        if s <= 0.0:
            return 0.0
        return self.storage(s) / self.front_flux(s)

    def _integrate(self, f, s):
        acc = 0.0
        for i in range(len(self.segs)):
            a, b = self.starts[i], min(self.starts[i + 1], s)
            if b > a:
                val, _ = quad(f, a, b, epsabs=0.0, epsrel=1e-13, limit=400)
                acc += val
        return acc

    def time_at(self, s):
        return self._integrate(self.dtds, s)

    def evaporated_to(self, s):
        return self._integrate(lambda x: self.evaporating(x) * self.dtds(x), s)

    def pore(self, s):
        return sum(self.segs[i]["porosity"] * self.segs[i]["width"] * self.segs[i]["thickness"] * (b - a)
                   for i, a, b in self.wet(s))

    def stall(self):
        if self.front_flux(self.length) > 0.0:
            return None
        return brentq(self.front_flux, 1e-6 * self.length, self.length, xtol=1e-16, rtol=1e-15)

    def exhaustion(self, volume):
        """(time, position) where the sample runs out."""
        end = self.stall() or self.length
        intake = lambda s: self.pore(s) + self.evaporated_to(s) - volume
        top = end if self.stall() is None else end * (1 - 1e-6)
        if intake(top) < 0.0:
            assert self.stall() is None
            rate = self.evaporating(self.length)
            return self.time_at(self.length) + -intake(self.length) / rate, self.length
        s = brentq(intake, 1e-9 * end, top, xtol=1e-16, rtol=1e-15)
        return self.time_at(s), s


def uniform_case():
    psi, phi, h, e, w, k, mu = 8.344e-6, 0.75, 220e-6, 0.06e-6, 4e-3, 2e-12, 1.002e-3
    pc = psi * phi * mu / (2 * k)
    path = Path([seg(0.2, w, h, phi, k, pc, 0.0, 1.0)], mu, 998.2, e)
    smax = math.sqrt(psi * phi * h / e)
    tau = phi * h / e
    positions = [0.001, 0.01, 0.04, 0.1, 0.15]
    closed = [-tau * math.log1p(-(s / smax) ** 2) for s in positions]
    quadded = [path.time_at(s) for s in positions]
    worst = max(abs(a / b - 1) for a, b in zip(quadded, closed))
    times = [10.0, 200.0, 3000.0]
    fronts = [smax * math.sqrt(-math.expm1(-t / tau)) for t in times]
    return {
        "inputs": {"segments": path.segs, "viscosity": mu, "density": 998.2, "evaporation": e, "inlet_pressure": 0.0},
        "washburn": psi, "s_max": smax, "stall_brentq": path.stall(),
        "positions": positions, "times": closed, "times_by_quad": quadded, "quad_vs_closed_max_rel": worst,
        "at_times": times, "fronts": fronts,
        "late_at_40mm": closed[2] / (0.04 ** 2 / psi) - 1.0,
    }


def multi_path(strip_length, e):
    mu, rho = 1.002e-3, 998.2
    segs = [
        seg(0.015, 3e-3, 220e-6, 0.75, 2e-12, 1567.6, 0.0, 2.0),
        seg(0.025, 1.5e-3, 180e-6, 0.69, 1e-12, 3000.0, 10.0, 1.0),
        seg(strip_length, 4e-3, 220e-6, 0.75, 2e-12, 1567.6, 0.0, 1.0),
    ]
    return Path(segs, mu, rho, e, p_in=50.0)


def multi_case():
    path = multi_path(0.02, 0.06e-6)
    positions = [0.005, 0.015, 0.03, 0.04, 0.05, 0.06]
    times = [path.time_at(s) for s in positions]
    evaporated = [path.evaporated_to(s) for s in positions]
    pore_total = path.pore(path.length)
    v_before = 0.6 * pore_total
    v_after = pore_total + 1.5 * path.evaporated_to(path.length)
    ex1, ex2 = path.exhaustion(v_before), path.exhaustion(v_after)
    dry = multi_path(0.02, 0.0)
    return {
        "inputs": {"segments": path.segs, "viscosity": path.mu, "density": path.rho, "evaporation": path.e,
                   "inlet_pressure": path.p_in},
        "positions": positions, "times": times, "evaporated": evaporated,
        "times_without_evaporation": [dry.time_at(s) for s in positions],
        "samples": [v_before, v_after],
        "exhausted_s": [ex1[0], ex2[0]], "exhausted_at": [ex1[1], ex2[1]],
    }


def stall_case():
    path = multi_path(0.3, 0.06e-6)
    stall = path.stall()
    positions = [0.05, 0.07, 0.085]
    return {
        "inputs": {"segments": path.segs, "viscosity": path.mu, "density": path.rho, "evaporation": path.e,
                   "inlet_pressure": path.p_in},
        "stall": stall, "positions": positions, "times": [path.time_at(s) for s in positions],
        "samples": [3e-8], "exhausted_s": [path.exhaustion(3e-8)[0]], "exhausted_at": [path.exhaustion(3e-8)[1]],
    }


def main():
    out = {"uniform": uniform_case(), "multi": multi_case(), "stall": stall_case()}
    u = out["uniform"]
    print(f"uniform: s_max {u['s_max'] * 1e3:.4f} mm (brentq {u['stall_brentq'] * 1e3:.4f}); quad vs closed "
          f"{u['quad_vs_closed_max_rel']:.2e}; 40 mm arrives {100 * u['late_at_40mm']:.2f} % late")
    m = out["multi"]
    for s, t, t0, v in zip(m["positions"], m["times"], m["times_without_evaporation"], m["evaporated"]):
        print(f"multi: s {s * 1e3:6.1f} mm  t {t:12.6f} s (dry {t0:12.6f})  evaporated {v * 1e9:.6f} uL")
    print(f"multi: exhausted {m['exhausted_s']} s at {m['exhausted_at']} m for {m['samples']} m^3")
    st = out["stall"]
    print(f"stall: {st['stall'] * 1e3:.6f} mm; times {st['times']}; exhausted {st['exhausted_s']}")
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "evaporation.json"), "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()

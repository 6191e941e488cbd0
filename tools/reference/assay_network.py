#!/usr/bin/env python3
"""Independent reference: Lucas-Washburn fronts on a branching tree of paper (issue 23, item 3).

Written from the physics with numpy + scipy, without the Rust source.  SI; writes
assay_network.json next to this file.

Model
-----
Edges (segments) form a tree rooted at an inlet at pressure P_in.  An edge starts to wet when
its parent is full.  Along a wet length x of an edge (resistance per length r = mu/(k w h),
sink per length q = e n w, head per length g = rho G sin(alpha)):
    p_up - p_down = r (x Q_down + q x^2 / 2) + g x,     Q_up = Q_down + q x.
A partly wet edge ends at its front, p_down = -P_c; a full edge with no active child carries
Q_down = 0; at a junction (the far end of a full edge with active children) the flux balance
Q_down(parent) = sum Q_up(children) holds.  The unknown junction pressures solve a linear
system (numpy.linalg.solve) at each right-hand-side evaluation, every Q_down follows, and
each front moves at dx/dt = Q_down / (phi w h).  An edge at the inlet starts with an infinite
flux: it is integrated in y = x^2.  solve_ivp (DOP853, rtol 1e-13) runs from event to event;
events: each active front reaching its edge's end (then its children start at x = 0).
"""
import json
import math
import os

import numpy as np
from scipy.integrate import solve_ivp

G = 9.80665


def edge(parent, length, width, thickness, porosity, permeability, pc, incline_deg=0.0, faces=1.0):
    return dict(parent=parent, length=length, width=width, thickness=thickness, porosity=porosity,
                permeability=permeability, capillary_pressure=pc, incline_deg=incline_deg, faces=faces)


class Tree:
    def __init__(self, edges, mu, rho, e, p_in):
        self.edges, self.mu, self.rho, self.e, self.p_in = edges, mu, rho, e, p_in
        self.children = [[j for j, c in enumerate(edges) if c["parent"] == i] for i in range(len(edges))]

    def coeff(self, i):
        c = self.edges[i]
        r = self.mu / (c["permeability"] * c["width"] * c["thickness"])
        q = self.e * c["faces"] * c["width"]
        g = self.rho * G * math.sin(math.radians(c["incline_deg"]))
        return r, q, g

    def storage(self, i):
        c = self.edges[i]
        return c["porosity"] * c["width"] * c["thickness"]

    def q_down(self, x, full, active):
        """Q_down of every active edge for wet lengths x.  A front whose flux would be
        negative (it would recede) is held: it carries no flux, and the system is solved again
        without it, until every moving front draws liquid."""
        blocked = [False] * len(self.edges)
        for _ in range(len(self.edges) + 1):
            out = self.q_down_with(x, full, active, blocked)
            bad = [i for i in range(len(self.edges)) if active[i] and not full[i] and not blocked[i] and out[i] < 0]
            if not bad:
                return out
            for i in bad:
                blocked[i] = True
        return out

    def q_down_with(self, x, full, active, blocked):
        n = len(self.edges)
        junctions = [i for i in range(n) if active[i] and full[i] and any(active[j] for j in self.children[i])]
        index = {i: k for k, i in enumerate(junctions)}
        m = len(junctions)
        # Unknowns: the pressure at the far end of each junction edge.  Each active edge's
        # Q_down is affine in its upstream and downstream pressures.
        def upstream(i):  # (row vector, constant) of the upstream pressure
            vec = np.zeros(m)
            p = self.edges[i]["parent"]
            if p is None:
                return vec, self.p_in
            vec[index[p]] = 1.0
            return vec, 0.0

        def qdown_affine(i):  # Q_down = vec . P + const
            r, q, g = self.coeff(i)
            xi = x[i]
            uv, uc = upstream(i)
            drop = r * q * xi * xi / 2 + g * xi
            if blocked[i]:
                return np.zeros(m), 0.0
            if not full[i]:
                pd_v, pd_c = np.zeros(m), -self.edges[i]["capillary_pressure"]
            elif i in index:
                pd_v, pd_c = np.zeros(m), 0.0
                pd_v[index[i]] = 1.0
            else:
                return np.zeros(m), 0.0
            return (uv - pd_v) / (r * xi), (uc - pd_c - drop) / (r * xi)

        A, b = np.zeros((m, m)), np.zeros(m)
        for k, i in enumerate(junctions):
            v, c = qdown_affine(i)
            A[k] += v
            b[k] -= c
            for j in self.children[i]:
                if not active[j]:
                    continue
                vj, cj = qdown_affine(j)
                _, qj, _ = self.coeff(j)
                A[k] -= vj
                b[k] += cj + qj * x[j]
        P = np.linalg.solve(A, b) if m else np.zeros(0)
        out = np.zeros(n)
        for i in range(n):
            if active[i]:
                v, c = qdown_affine(i)
                out[i] = v @ P + c
        return out

    def run(self, t_end):
        n = len(self.edges)
        full = [False] * n
        arrival = [None] * n
        t, x = 0.0, np.zeros(n)
        while True:
            active = [self.edges[i]["parent"] is None or full[self.edges[i]["parent"]] for i in range(n)]
            moving = [i for i in range(n) if active[i] and not full[i]]
            if not moving:
                break
            root = [self.edges[i]["parent"] is None for i in range(n)]

            def state(x):
                return np.array([x[i] ** 2 if root[i] else x[i] for i in moving])

            def unstate(s):
                xx = x.copy()
                for k, i in enumerate(moving):
                    xx[i] = math.sqrt(max(s[k], 0.0)) if root[i] else max(s[k], 0.0)
                return xx

            def rhs(_t, s):
                xx = unstate(s)
                xx_eval = xx.copy()
                for i in moving:
                    xx_eval[i] = max(xx[i], 1e-9 * self.edges[i]["length"])
                qd = self.q_down(xx_eval, full, active)
                out = []
                for i in moving:
                    v = max(qd[i], 0.0) / self.storage(i)
                    out.append(2 * xx_eval[i] * v if root[i] else v)
                return out

            events = []
            for k, i in enumerate(moving):
                L = self.edges[i]["length"]
                target = L * L if root[i] else L
                ev = (lambda kk, tt: (lambda _t, s: s[kk] - tt))(k, target)
                ev.terminal = True
                ev.direction = 1
                events.append(ev)
            atol = [1e-14 * (self.edges[i]["length"] ** 2 if root[i] else self.edges[i]["length"]) for i in moving]
            sol = solve_ivp(rhs, (t, t_end), state(x), method="DOP853", rtol=1e-13, atol=atol,
                            events=events, dense_output=False)
            if sol.status != 1:
                print("solve_ivp:", sol.status, sol.message, t)
                break
            hit = [k for k, te in enumerate(sol.t_events) if len(te)]
            k = hit[0]
            i = moving[k]
            t = sol.t_events[k][0]
            x = unstate(sol.y_events[k][0])
            x[i] = self.edges[i]["length"]
            full[i] = True
            arrival[i] = t
        return arrival


def papers():
    mu, rho = 1.002e-3, 998.2
    g41 = dict(thickness=220e-6, porosity=0.75, permeability=2e-12, pc=1567.6)
    g1 = dict(thickness=180e-6, porosity=0.69, permeability=1e-12, pc=3000.0)
    return mu, rho, g41, g1


def symmetric(e):
    mu, rho, g41, _ = papers()
    edges = [edge(None, 0.02, 4e-3, **g41, faces=2.0),
             edge(0, 0.015, 2e-3, **g41, faces=2.0), edge(0, 0.015, 2e-3, **g41, faces=2.0),
             edge(1, 0.02, 4e-3, **g41), edge(2, 0.02, 4e-3, **g41)]
    return Tree(edges, mu, rho, e, 0.0)


def asymmetric(e):
    mu, rho, g41, g1 = papers()
    edges = [edge(None, 0.02, 4e-3, **g41, faces=2.0),           # 0 trunk
             edge(0, 0.01, 2e-3, **g41, faces=2.0),              # 1 to valve A
             edge(0, 0.03, 1.5e-3, **g1, incline_deg=5.0, faces=1.0),  # 2 to valve B, backed
             edge(1, 0.02, 4e-3, **g41),                          # 3 strip A
             edge(2, 0.015, 1.0e-3, **g1, faces=2.0),            # 4 neck of B
             edge(4, 0.02, 4e-3, **g41)]                          # 5 strip B
    return Tree(edges, mu, rho, e, 20.0)


def main():
    out = {}
    for name, tree in [("symmetric", symmetric(0.0)), ("asymmetric", asymmetric(0.0)),
                       ("asymmetric_evaporating", asymmetric(0.06e-6))]:
        arrival = tree.run(5000.0)
        out[name] = {"inputs": {"edges": tree.edges, "viscosity": tree.mu, "density": tree.rho,
                                "evaporation": tree.e, "inlet_pressure": tree.p_in},
                     "arrival_s": arrival}
        print(name, ["%.9f" % a if a is not None else None for a in arrival])
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "assay_network.json"), "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Similarity (Boltzmann) profiles of Richards' equation from `fronts` (PyPI), for bmac issue 24.

Written from the physics, not from the Rust source. A semi-infinite uniform paper, initially at
water content theta_i, with its inlet x = 0 held at theta_b from t = 0:

    d theta/dt = d/dx ( D(theta) d theta/dx ),   theta = f(o),  o = x / sqrt(t)

`fronts.solve` shoots on the ODE in o. Diffusivities (fronts.D):
  van Genuchten-Mualem  D = K (1-m) Se^(l-1/m) / (alpha m dtheta) [(1-Se^(1/m))^(-m) + (1-Se^(1/m))^m - 2],
                        l = 0.5, m = 1 - 1/n
  Brooks-Corey          D = K Se^(1/lam + l + 1) / (alpha lam dtheta), l = 1 (k_r = Se^(3+2/lam)),
                        alpha = 1 / entry head
with K = k rho g / mu. D = inf at saturation for van Genuchten, so its inlet is theta_s - 1e-7
(as in fronts' own HF135 example). fronts' ODE tolerances are tightened (see _tight_solve_ivp:
its defaults, rtol 1e-3, would make the table good to about 1e-3 only). Output: richards_similarity.json next to this script, per
material the parameters, the sorptivity, and theta at a list of o (m/s^0.5).

    /work/venv-ref/bin/pip install fronts     # 1.2.13
    /work/venv-ref/bin/python tools/reference/richards_similarity.py
"""
import json
import os

import numpy as np
import fronts
import fronts._semiinfinite as _semiinfinite
from fronts.D import van_genuchten, brooks_and_corey
from scipy.integrate import solve_ivp as _scipy_solve_ivp


def _tight_solve_ivp(*args, **kwargs):
    """fronts calls scipy's solve_ivp with its default tolerances (rtol 1e-3, atol 1e-6), which
    limits its profiles to about 1e-3; the reference tightens them to rtol 1e-11, atol 1e-13."""
    kwargs.setdefault("rtol", 1e-11)
    kwargs.setdefault("atol", 1e-13)
    return _scipy_solve_ivp(*args, **kwargs)


_semiinfinite.solve_ivp = _tight_solve_ivp

CASES = {
    # HF135 nitrocellulose, Buser 2016 thesis, as in fronts' and porousMultiphaseFoam's HF135 case.
    "hf135_vg": dict(model="van-genuchten", alpha=0.2555, n=2.3521, k=5.50e-13, rho=1000.0, mu=1e-3, g=9.81,
                     theta_r=0.0473, theta_s=0.945, theta_i=0.102755, theta_b=0.945 - 1e-7),
    # A filter-paper-like van Genuchten material.
    "paper_vg": dict(model="van-genuchten", alpha=2.0, n=3.0, k=2.0e-12, rho=1000.0, mu=1e-3, g=9.81,
                     theta_r=0.0, theta_s=0.75, theta_i=0.01, theta_b=0.75 - 1e-7),
    # A Brooks-Corey material (finite D at saturation, so the inlet is exactly theta_s).
    "bc": dict(model="brooks-corey", alpha=5.0, lam=2.0, k=1.0e-12, rho=1000.0, mu=1e-3, g=9.81,
               theta_r=0.02, theta_s=0.7, theta_i=0.05, theta_b=0.7),
}


def solve(c):
    K = c["k"] * c["rho"] * c["g"] / c["mu"]
    rng = (c["theta_r"], c["theta_s"])
    if c["model"] == "van-genuchten":
        D = van_genuchten(n=c["n"], alpha=c["alpha"], Ks=K, theta_range=rng)
    else:
        D = brooks_and_corey(n=c["lam"], l=1.0, alpha=c["alpha"], Ks=K, theta_range=rng)
    sol = fronts.solve(D=D, i=c["theta_i"], b=c["theta_b"], itol=1e-7)
    return K, sol


def main():
    out = {"_source": "fronts %s (PyPI), fronts.solve(itol=1e-7), solve_ivp rtol 1e-11 atol 1e-13 (Radau)" % fronts.__version__}
    for name, c in CASES.items():
        K, sol = solve(c)
        # o where theta runs from theta_b to theta_i: up to where theta - theta_i < 1e-6 of the range.
        o_max = 1e-4
        while sol(o=o_max) - c["theta_i"] > 1e-6 * (c["theta_b"] - c["theta_i"]):
            o_max *= 1.2
        o = np.linspace(0.0, o_max, 81)
        theta = sol(o=o)
        out[name] = dict(c, conductivity_m_s=K, sorptivity=float(sol.sorptivity()),
                         o=[float(v) for v in o], theta=[float(v) for v in theta])
        print(f"{name}: K = {K:.6e} m/s, sorptivity = {sol.sorptivity():.9e} m/s^0.5, o_max = {o_max:.4e}")
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "richards_similarity.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()

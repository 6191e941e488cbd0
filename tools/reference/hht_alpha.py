#!/usr/bin/env python3
"""Independent reference for the HHT-alpha time integrator on a SDOF oscillator.

Method (Hilber, Hughes & Taylor 1977), written with alpha >= 0 (HHT's paper uses
alpha <= 0; here alpha_here = -alpha_HHT):

    M a_{n+1} + (1-alpha)(C v_{n+1} + K u_{n+1}) + alpha (C v_n + K u_n)
        = (1-alpha) F_{n+1} + alpha F_n
    u_{n+1} = u_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}]
    v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}]
    beta = (1+alpha)^2 / 4,   gamma = 1/2 + alpha,   alpha in [0, 1/3]

SDOF: M = 1, K = w^2, C = 2 zeta w,  T = 2 pi / w.

(a) Amplification matrix A (state x = (u, v, a)), x_{n+1} = A x_n for F = 0, built
    as A = L^{-1} R from the three linear relations above.  For the principal
    (complex) eigenvalue pair  lambda = exp(Omega_bar (-xi_bar +- i)):
        Omega_bar = arg(lambda),  T_bar = 2 pi dt / Omega_bar,
        period error = (T_bar - T)/T,   xi_bar = -ln|lambda| / arg(lambda).
    rho = spectral radius of A (max |eigenvalue|, principal or spurious).
    For zeta > 0 the exact solution itself has, by the same definition,
    xi_exact = zeta / sqrt(1 - zeta^2) and T_d = T / sqrt(1 - zeta^2); the
    algorithm's added damping is xi_bar - xi_exact.
    Note: for dt/T >= 1/2 the exact phase per step is >= pi and cannot be
    represented by arg(lambda) in (0, pi]; the period "error" there is the
    principal root's (aliased, strongly elongated) period, reported as is.

(b) The recurrence is run directly (no matrix) for 1000 steps from u=1, v=0,
    a=-K; the decay per step is the least-squares slope of
    ln sqrt((v + zeta w u)^2 + (wd u)^2) (the exact oscillator's amplitude, which
    decays as exp(-zeta w t) without ripple) over steps 200..1000 (or until underflow) and is compared with
    rho (both also expressed per natural period T: rho^(T/dt)).

(c) Forced response, from rest (u = v = 0, a(0) = F(0)/M = 0), of
        u'' + 2 zeta w u' + w^2 u = F(t)/M,  F = F0 t / t_r,  F0 = w^2 M
    (so the static response is t/t_r).  Exact closed form (wd = w sqrt(1-zeta^2)):
        r(t) = (1/t_r) [ t - 2 zeta / w
                 + exp(-zeta w t) ( (2 zeta / w) cos(wd t)
                                    + ((2 zeta^2 - 1)/wd) sin(wd t) ) ]
    (check: r(0) = 0, r'(0) = (1/t_r)[1 - 2 zeta^2 + 2 zeta^2 - 1] = 0).
    Ramp-then-hold F = F0 min(t/t_r, 1): by superposition
        u(t) = r(t) - H(t - t_r) r(t - t_r).
    Parameters: alpha = 0.05, zeta = 0.05, w = 2 pi 23 rad/s, t_r = 0.2 s,
    dt = T/10, T/20, T/40, T/80 (0.1, 0.2, 0.3 s are then exact step points:
    0.1 s = 2.3 T).  Errors are measured at the step points on [0, 0.3 s].

Writes hht_alpha.json beside this file.
"""
import json
import math
import os

import numpy as np

ALPHAS = [0.0, 0.05, 0.1, 1.0 / 3.0]
ZETAS = [0.0, 0.05]
DT_OVER_T = [0.01, 0.025, 0.05, 0.1, 0.5, 1.0, 10.0, 100.0]


def params(alpha):
    return (1.0 + alpha) ** 2 / 4.0, 0.5 + alpha


def amplification_matrix(alpha, zeta, omega, dt):
    beta, gamma = params(alpha)
    M, K, C = 1.0, omega ** 2, 2.0 * zeta * omega
    # unknowns x1 = (u1, v1, a1); L x1 = R x0
    L = np.array([
        [1.0, 0.0, -beta * dt * dt],
        [0.0, 1.0, -gamma * dt],
        [(1 - alpha) * K, (1 - alpha) * C, M],
    ])
    R = np.array([
        [1.0, dt, dt * dt * (0.5 - beta)],
        [0.0, 1.0, dt * (1 - gamma)],
        [-alpha * K, -alpha * C, 0.0],
    ])
    return np.linalg.solve(L, R)


def spectral_properties(alpha, zeta, dt_over_T):
    omega = 1.0
    T = 2 * math.pi / omega
    dt = dt_over_T * T
    A = amplification_matrix(alpha, zeta, omega, dt)
    lam = np.linalg.eigvals(A)
    rho = float(np.max(np.abs(lam)))
    cplx = [l for l in lam if abs(l.imag) > 1e-14 * max(1.0, abs(l))]
    out = {"alpha": alpha, "zeta": zeta, "dt_over_T": dt_over_T, "rho": rho,
           "eigenvalues": [[float(l.real), float(l.imag)] for l in lam]}
    if cplx:
        lp = max(cplx, key=lambda l: l.imag)
        Ob = math.atan2(lp.imag, lp.real)
        Tbar = 2 * math.pi * dt / Ob
        xi = -math.log(abs(lp)) / Ob
        xi_exact = zeta / math.sqrt(1 - zeta ** 2)
        Td = T / math.sqrt(1 - zeta ** 2)
        spurious = [l for l in lam if abs(l.imag) <= 1e-14 * max(1.0, abs(l))]
        out.update({
            "principal_abs": float(abs(lp)),
            "principal_arg": Ob,
            "period_error": (Tbar - T) / T,
            "period_error_vs_damped": (Tbar - Td) / Td,
            "xi_bar": xi,
            "xi_exact_same_definition": xi_exact,
            "xi_added": xi - xi_exact,
            "amplitude_ratio_per_period": float(abs(lp)) ** (T / dt),
            "spurious_root": float(spurious[0].real) if spurious else None,
            "oscillatory": True,
        })
    else:
        out.update({"principal_abs": None, "principal_arg": None, "period_error": None,
                    "period_error_vs_damped": None, "xi_bar": None,
                    "xi_exact_same_definition": zeta / math.sqrt(1 - zeta ** 2),
                    "xi_added": None, "amplitude_ratio_per_period": None,
                    "spurious_root": None, "oscillatory": False})
    out["rho_per_period"] = rho ** (T / dt)
    return out


def hht_run(alpha, zeta, omega, dt, nsteps, force=None, u0=0.0, v0=0.0):
    """Direct HHT-alpha recurrence; force(t) -> F (M = 1).  Returns arrays t,u,v,a."""
    beta, gamma = params(alpha)
    M, K, C = 1.0, omega ** 2, 2.0 * zeta * omega
    F = force if force is not None else (lambda t: 0.0)
    u = np.empty(nsteps + 1)
    v = np.empty(nsteps + 1)
    a = np.empty(nsteps + 1)
    u[0], v[0] = u0, v0
    a[0] = (F(0.0) - C * v0 - K * u0) / M
    lhs = M + (1 - alpha) * (gamma * dt * C + beta * dt * dt * K)
    for n in range(nsteps):
        tn, tn1 = n * dt, (n + 1) * dt
        us = u[n] + dt * v[n] + dt * dt * (0.5 - beta) * a[n]
        vs = v[n] + dt * (1 - gamma) * a[n]
        rhs = ((1 - alpha) * F(tn1) + alpha * F(tn)
               - (1 - alpha) * (C * vs + K * us) - alpha * (C * v[n] + K * u[n]))
        a[n + 1] = rhs / lhs
        u[n + 1] = us + beta * dt * dt * a[n + 1]
        v[n + 1] = vs + gamma * dt * a[n + 1]
    t = dt * np.arange(nsteps + 1)
    return t, u, v, a


def measured_decay(alpha, zeta, dt_over_T, nsteps=1000):
    omega = 1.0
    T = 2 * math.pi
    dt = dt_over_T * T
    _, u, v, a = hht_run(alpha, zeta, omega, dt, nsteps, u0=1.0, v0=0.0)
    wd = omega * math.sqrt(1 - zeta ** 2)
    nrm = np.sqrt((v + zeta * omega * u) ** 2 + (wd * u) ** 2)   # exact invariant ~ exp(-zeta w t)
    n = np.arange(nsteps + 1)
    ok = (n >= 200) & (nrm > 1e-250)
    if ok.sum() < 10:            # very fast decay: use the early part
        ok = (n >= 5) & (nrm > 1e-250)
    if ok.sum() < 3:
        return None
    slope = np.polyfit(n[ok], np.log(nrm[ok]), 1)[0]
    return math.exp(slope)


# ---------------------------------------------------------------- forced response
def ramp_exact(t, zeta, omega, t_r):
    t = np.asarray(t, dtype=float)
    wd = omega * math.sqrt(1 - zeta ** 2)
    r = (t - 2 * zeta / omega + np.exp(-zeta * omega * t) * (
        (2 * zeta / omega) * np.cos(wd * t) + ((2 * zeta ** 2 - 1) / wd) * np.sin(wd * t))) / t_r
    return np.where(t > 0, r, 0.0)


def hold_exact(t, zeta, omega, t_r):
    t = np.asarray(t, dtype=float)
    return ramp_exact(t, zeta, omega, t_r) - np.where(
        t > t_r, ramp_exact(np.maximum(t - t_r, 0.0), zeta, omega, t_r), 0.0)


def forced_study():
    alpha, zeta = 0.05, 0.05
    omega = 2 * math.pi * 23.0
    T = 2 * math.pi / omega
    t_r = 0.2
    F0 = omega ** 2
    t_end = 0.3
    samples = [0.1, 0.2, 0.3]
    res = {"alpha": alpha, "zeta": zeta, "omega_rad_s": omega, "t_r_s": t_r, "F0": F0,
           "M": 1.0, "K": omega ** 2, "C": 2 * zeta * omega, "sample_times_s": samples}
    for name, load, exact in (
            ("ramp", lambda t: F0 * t / t_r, ramp_exact),
            ("ramp_hold", lambda t: F0 * min(t / t_r, 1.0), hold_exact)):
        block = {"exact_at_samples": [float(exact(s, zeta, omega, t_r)) for s in samples],
                 "static_at_samples": [min(s / t_r, 1.0) if name == "ramp_hold" else s / t_r
                                       for s in samples],
                 "runs": []}
        prev = None
        for N in (10, 20, 40, 80):
            dt = T / N
            nsteps = int(round(t_end / dt))
            assert abs(nsteps * dt - t_end) < 1e-12
            t, u, _, _ = hht_run(alpha, zeta, omega, dt, nsteps, force=load)
            ue = exact(t, zeta, omega, t_r)
            err = float(np.max(np.abs(u - ue)))
            idx = [int(round(s / dt)) for s in samples]
            run = {"steps_per_period": N, "dt_s": dt, "nsteps": nsteps,
                   "u_at_samples": [float(u[i]) for i in idx],
                   "err_at_samples": [float(u[i] - ue[i]) for i in idx],
                   "max_abs_err": err,
                   "observed_order": (math.log(prev / err, 2) if prev else None)}
            prev = err
            block["runs"].append(run)
        res[name] = block
    return res


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    table = []
    for alpha in ALPHAS:
        for zeta in ZETAS:
            for r in DT_OVER_T:
                p = spectral_properties(alpha, zeta, r)
                p["measured_decay_per_step"] = measured_decay(alpha, zeta, r)
                p["measured_decay_per_period"] = (p["measured_decay_per_step"] ** (1.0 / r)
                                                  if p["measured_decay_per_step"] else None)
                table.append(p)

    def f(x, fmt):
        return ("%" + fmt) % x if x is not None else "   (real)   "

    print("HHT-alpha SDOF amplification (M=1, K=w^2, C=2 zeta w); per-period = per-step^(T/dt)")
    print("%6s %5s %7s %12s %12s %12s %12s %12s %12s" % (
        "alpha", "zeta", "dt/T", "rho", "(Tb-T)/T", "xi_bar", "xi_added",
        "rho^(T/dt)", "meas/period"))
    for p in table:
        print("%6.4f %5.2f %7.3f %12.6g %s %s %s %12.6g %s" % (
            p["alpha"], p["zeta"], p["dt_over_T"], p["rho"],
            f(p["period_error"], "12.5g"), f(p["xi_bar"], "12.5g"),
            f(p["xi_added"], "12.5g"), p["rho_per_period"],
            f(p["measured_decay_per_period"], "12.6g")))
    rel = [abs(p["measured_decay_per_period"] / p["rho_per_period"] - 1) for p in table
           if p["measured_decay_per_period"]]
    print("max relative difference, measured decay per period vs rho^(T/dt): %.2e" % max(rel))
    # the specific question
    q = spectral_properties(0.05, 0.0, 1.0 / 40.0)
    print("\nalpha=0.05, zeta=0, 40 steps/period: xi_bar = %.6e (%.4f %%), "
          "amplitude ratio per period = %.8f (loss %.4f %%), period error = %.6e"
          % (q["xi_bar"], 100 * q["xi_bar"], q["amplitude_ratio_per_period"],
             100 * (1 - q["amplitude_ratio_per_period"]), q["period_error"]))
    # small-Omega asymptotics for reference
    Om = 2 * math.pi / 40
    q2 = spectral_properties(0.05, 0.0, 0.01)
    print("  xi_bar scales as Omega^3: xi(dt/T=0.025)/xi(dt/T=0.01) = %.3f vs 2.5^3 = 15.625;"
          " the '0.4 %%' figure equals alpha*Omega/2 = %.5f, a first-order estimate that"
          " HHT (2nd order, xi_bar = O(Omega^3)) does not have"
          % (q["xi_bar"] / q2["xi_bar"], 0.05 * Om / 2))

    forced = forced_study()
    for name in ("ramp", "ramp_hold"):
        b = forced[name]
        print("\nForced %s: alpha=0.05 zeta=0.05 w=2pi*23 t_r=0.2 F0=w^2; exact u(0.1,0.2,0.3) = %s"
              % (name, ", ".join("%.10f" % x for x in b["exact_at_samples"])))
        print("%6s %14s %14s %14s %12s %7s" % ("T/dt", "u(0.1)", "u(0.2)", "u(0.3)",
                                              "max|err|", "order"))
        for r in b["runs"]:
            print("%6d %14.10f %14.10f %14.10f %12.4e %7s" % (
                r["steps_per_period"], *r["u_at_samples"], r["max_abs_err"],
                "%.3f" % r["observed_order"] if r["observed_order"] else "-"))

    out = {"description": "HHT-alpha SDOF reference (alpha>=0 convention, beta=(1+alpha)^2/4, "
                          "gamma=1/2+alpha); see hht_alpha.py docstring",
           "spectral": table,
           "max_rel_diff_measured_vs_rho_per_period": max(rel),
           "question_40_steps_alpha_0.05": q,
           "forced": forced}
    with open(os.path.join(here, "hht_alpha.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    print("\nwrote", os.path.join(here, "hht_alpha.json"))


if __name__ == "__main__":
    main()

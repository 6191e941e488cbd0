#!/usr/bin/env python3
"""Independent reference on strips other than the seed's: the dynamic, geometrically exact
chain of dynamic_strip.py (same model, same integrator, same convergence runs), run on the
seed valve's paper, tape and water (Whatman 41 at its catalogue psi = 8.344 mm^2/s, damping
ratio 0.05) over strip lengths 10-30 mm and widths 2-8 mm, fed at the clamp and at the tip,
with the gaps 0.3, 0.5, 1 and 3 mm found in each run.  Written from docs/model.md and the
physics brief, never from bmac's source.

Without weight the width scales the bending stiffness EI and the mass per length m together,
so the equations of motion do not depend on it: the width cases are a check of that (they
agree to round-off) and of bmac's own width independence.

Cases (gravity none):
  clamp feed: lengths 10, 20, 30 mm x widths 2, 6, 8 mm;
              the grid's 16.667 x 8, 18.889 x 8 and 21.111 x 6 mm (linspace(10, 30, 10));
              valve A, 15 x 3 mm;
  tip feed:   lengths 10, 20, 30 mm at width 6 mm.
Each case is run at K = 80, 160, 320 links (tol 1e-5) and K = 160 at tol 1e-6; the K = 320
run is reported and the uncertainty is formed as in dynamic_strip.py.

Usage: dynamic_strips.py [--workers N] [--reuse]   writes dynamic_strips.json
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import pickle
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dynamic_strip as ds  # noqa: E402

PSI_MM2_S = 8.344
ZETA = 0.05
GAPS_MM = (0.3, 0.5, 1.0, 3.0)
GRID = [10.0 + 20.0 * k / 9.0 for k in range(10)]
CASES = ([(l, w, "clamp") for l in (10.0, 20.0, 30.0) for w in (2.0, 6.0, 8.0)]
         + [(GRID[3], 8.0, "clamp"), (GRID[4], 8.0, "clamp"), (GRID[5], 6.0, "clamp"), (15.0, 3.0, "clamp")]
         + [(l, 6.0, "tip") for l in (10.0, 20.0, 30.0)])
K_COARSE, K_MID, K_FINE, TOL, TOL_FINE = 80, 160, 320, 1e-5, 1e-6
RUNS = [(K_FINE, TOL), (K_MID, TOL), (K_COARSE, TOL), (K_MID, TOL_FINE)]
CACHE = "/tmp/dynamic_strips_runs.pkl"


def _task(args):
    (length_mm, width_mm, feed), K, tol = args
    ds.set_strip(length_mm * 1e-3, width_mm * 1e-3)
    r = ds.simulate(K, PSI_MM2_S * 1e-6, ZETA, feed, "none", tol, gaps=GAPS_MM)
    return args, r


def entries_of(case, results):
    """The table's entries of one strip: one per gap."""
    length_mm, width_mm, feed = case
    ds.set_strip(length_mm * 1e-3, width_mm * 1e-3)
    psi = PSI_MM2_S * 1e-6
    R3, R2, R1, R2f = (results[(case, K, tol)] for K, tol in RUNS)
    qs = ds.QuasiStatic(feed, "none")
    z_max_qs, _ = qs.maximum()
    zs = ds.spatial_estimate(R1["z_max_mm"], R2["z_max_mm"], R3["z_max_mm"])
    zt = ds.temporal_estimate(R2["z_max_mm"], R2f["z_max_mm"])
    u_z = (zs["u"] + zt) / R3["z_max_mm"]
    out = []
    for g in GAPS_MM:
        ts = ds.spatial_estimate(R1["t_act"][g], R2["t_act"][g], R3["t_act"][g])
        tt = ds.temporal_estimate(R2["t_act"][g], R2f["t_act"][g])
        ta = R3["t_act"][g]
        u_t = None if (ts["u"] is None or tt is None or ta is None) else (ts["u"] + tt) / ta
        lq = qs.first_crossing(g * 1e-3)
        out.append(dict(
            length_mm=length_mm, width_mm=width_mm, psi_mm2_s=PSI_MM2_S, zeta=ZETA, feed=feed,
            gravity="none", gap_mm=g,
            actuation_time_s=ta,
            actuation_time_quasi_static_s=None if lq is None else lq * lq / psi,
            tip_travel_max_mm=R3["z_max_mm"],
            tip_travel_max_time_s=R3["t_max"],
            tip_travel_max_quasi_static_mm=z_max_qs * 1e3,
            actuation_time_uncertainty_rel=u_t,
            tip_travel_max_uncertainty_rel=u_z,
            actuation_time_by_run_s={f"K{K_COARSE}": R1["t_act"][g], f"K{K_MID}": R2["t_act"][g],
                                     f"K{K_FINE}": ta, f"K{K_MID}_tol{TOL_FINE:g}": R2f["t_act"][g]},
            tip_travel_max_by_run_mm={f"K{K_COARSE}": R1["z_max_mm"], f"K{K_MID}": R2["z_max_mm"],
                                      f"K{K_FINE}": R3["z_max_mm"],
                                      f"K{K_MID}_tol{TOL_FINE:g}": R2f["z_max_mm"]},
            omega1_wet_rad_s=ds.OMEGA1, T1_s=ds.T1, full_wetting_time_s=ds.L ** 2 / psi,
            t_end_s=R3["t_end"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="reuse the runs cached in " + CACHE)
    args = ap.parse_args()
    t_start = time.time()
    results = {}
    if args.reuse and os.path.exists(CACHE):
        with open(CACHE, "rb") as f:
            results = pickle.load(f)
    tasks = [(c, K, tol) for c in CASES for (K, tol) in RUNS if (c, K, tol) not in results]
    tasks.sort(key=lambda a: -(a[1] * (3.0 if a[2] < TOL else 1.0)))
    print(f"{len(tasks)} runs on {args.workers} worker(s)", flush=True)
    import multiprocessing as mp
    with mp.get_context("fork").Pool(args.workers) as pool:
        for key, r in pool.imap_unordered(_task, tasks):
            results[key] = r
            with open(CACHE, "wb") as f:
                pickle.dump(results, f)
            print(f"  {key}: {r['cpu_s']:.1f} s cpu, {r['stats']['steps']} steps", flush=True)
    entries = [e for c in CASES for e in entries_of(c, results)]
    doc = dict(
        _model=dict(source="dynamic_strip.py's chain and integrator (its docstring), strip length and "
                           "width varied, psi = 8.344 mm^2/s, zeta = 0.05, gravity none",
                    runs=f"K = {K_COARSE}, {K_MID}, {K_FINE} at tol {TOL:g} and K = {K_MID} at tol "
                         f"{TOL_FINE:g}; K = {K_FINE} reported"),
        cases=entries,
        _timing=dict(wall_s=time.time() - t_start,
                     simulation_cpu_s_total=sum(r["cpu_s"] for r in results.values())))
    path = os.path.join(ds.HERE, "dynamic_strips.json")
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
    print(f"wrote {path}")
    for e in entries:
        print(f"{e['length_mm']:7.3f} {e['width_mm']:3g} {e['feed']:>5} gap {e['gap_mm']:3g}: "
              f"t {e['actuation_time_s']} (qs {e['actuation_time_quasi_static_s']}), "
              f"zmax {e['tip_travel_max_mm']:.6f}, unc {e['actuation_time_uncertainty_rel']}")


if __name__ == "__main__":
    main()

"""A design study as a notebook would run it, as a script (issue 25): sweep the delay channel of
valve B, rank the cases, plot the Pareto front with matplotlib, and render the best design's
animation with pyvista off screen. No shell and no files but the two pictures.

    pip install ./python pandas tqdm matplotlib pyvista
    python examples/notebook.py [OUT_DIR]      # writes OUT_DIR/pareto.png and OUT_DIR/best.png

`.ci/run` runs it. Each `# %%` cell is one notebook cell.
"""

# %% Imports; pictures go to OUT_DIR (default: a new temporary folder).
import pathlib
import re
import sys
import tempfile
import tomllib

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt
import pyvista as pv

import bmac

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(tempfile.mkdtemp(prefix="bmac-notebook-"))
OUT.mkdir(parents=True, exist_ok=True)
SWEEP = ROOT / "designs" / "sweep-delay-channel.toml"

# %% Sweep: 41 neck lengths x 4 strip lengths of valve B, one DataFrame row per case.
df = bmac.sweep(SWEEP)
print(f"{len(df)} cases, {int(df['feasible'].sum())} feasible")

# %% Rank: the sweep's objectives (timing error, then uptake) over the feasible cases.
ranked = bmac.rank(df, top=5)
best = ranked["selected"]
print(f"best: case {best['case_id']}, closes at {best['actuation_time_s']:.1f} s")
for row in ranked["ranked"]:
    print(f"  {row['case_id']}  rank {row['pareto_rank']}  error {row['actuation_error_s']:.2f} s  uptake {row['uptake_ul']:.2f} uL")

# %% The Pareto front: timing error against uptake, the front's cases joined.
feasible = df[df["feasible"] == True]  # noqa: E712 (an object column of True/False/None)
front = feasible[feasible["pareto_rank"] == 1].sort_values("actuation_error_s")
fig, ax = plt.subplots(figsize=(6, 4))
ax.scatter(feasible["actuation_error_s"], feasible["uptake_ul"], s=12, c="0.6", label="feasible cases")
ax.plot(front["actuation_error_s"], front["uptake_ul"], "o-", c="C3", label="Pareto front")
ax.plot([best["actuation_error_s"]], [best["uptake_ul"]], "*", ms=14, c="C0", label="selected")
ax.set_xlabel("|actuation time - 240 s| (s)")
ax.set_ylabel("uptake (uL)")
ax.set_xscale("symlog", linthresh=1.0)
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "pareto.png", dpi=120)
print(f"wrote {OUT / 'pareto.png'}")


# %% The best case as a design: the base design with the swept keys of its row.
def set_key(design: dict, key: str, value: float) -> None:
    """Set a dotted key (`feed.channel[1].length_mm`) in a design dict."""
    *path, last = key.split(".")
    node = design
    for part in path:
        m = re.fullmatch(r"(\w+)\[(\d+)\]", part)
        node = node[m.group(1)][int(m.group(2))] if m else node[part]
    node[last] = value


base = tomllib.loads((SWEEP.parent / tomllib.loads(SWEEP.read_text())["base"]).read_text())
for key in ("feed.channel[1].length_mm", "strip.length_mm"):
    set_key(base, key, best[key])
result = bmac.run(base)
assert result.actuation_time_s == best["actuation_time_s"], "the design reruns to its row"
print(result)

# %% Its animation, rendered off screen: the strip at actuation, coloured by saturation.
anim = bmac.animation(result, frames=30)
at = int(abs(anim.times - result.actuation_time_s).argmin())  # the actuation is a frame
t, strip = anim.times[at], anim.frames[at]
pv.OFF_SCREEN = True
plotter = pv.Plotter(off_screen=True, window_size=(900, 500))
plotter.add_mesh(strip, scalars="saturation", cmap="Blues", show_edges=False)
plotter.add_mesh(anim.pad, color="tan", opacity=0.6)
plotter.add_text(f"{result.name}, case {best['case_id']}, t = {t:.1f} s", font_size=10)
plotter.view_xz()
plotter.screenshot(OUT / "best.png")
plotter.close()
print(f"wrote {OUT / 'best.png'} (frame {at} of {len(anim)}, t = {anim.times[0]:g} .. {anim.times[-1]:g} s)")

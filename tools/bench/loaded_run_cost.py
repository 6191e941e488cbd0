#!/usr/bin/env python3
"""Wall time of `bmac run` on loaded and unloaded designs, two binaries alternating in one run
(BENCHMARKS.md, "The head on the curled strip and the facing corner").

    python3 tools/bench/loaded_run_cost.py OLD_BMAC NEW_BMAC [REPEATS]

Writes a markdown table: per design and binary, the median `wall_time_s`, `beam_solves`, the
actuation and full-wetting times.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def design(text_from, text_to, feed="clamp"):
    seed = open(os.path.join(ROOT, "designs", "seed-bmac.toml")).read()
    text = seed.replace(text_from, text_to).replace('side = "clamp"', f'side = "{feed}"')
    f = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
    f.write(text)
    f.close()
    return f.name


def main():
    old, new = sys.argv[1], sys.argv[2]
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 15
    bins = {"before": old, "now": new}
    designs = {
        "seed, tape face down, clamp-fed": design('gravity = "none"', 'gravity = "toward-tape"'),
        "seed, tape face down, tip-fed": design('gravity = "none"', 'gravity = "toward-tape"', "tip"),
        "seed, no gravity": os.path.join(ROOT, "designs", "seed-bmac.toml"),
        "assay valve B (tape face down)": os.path.join(ROOT, "designs", "assay-valve-b-substrate.toml"),
    }
    res = {}
    for _ in range(repeats):
        for dn, d in designs.items():
            for bn, b in bins.items():
                j = json.loads(subprocess.run([b, "run", d, "--format", "json"], capture_output=True, text=True).stdout)
                res.setdefault((dn, bn), []).append(j)
    print("| design | binary | wall time | beam solves | actuation | full wetting |\n|---|---|---|---|---|---|")
    for dn in designs:
        for bn in bins:
            r = res[(dn, bn)]
            wall = statistics.median(x["wall_time_s"] for x in r) * 1e3
            print(f"| {dn} | {bn} | {wall:.2f} ms | {r[0]['beam_solves']} | {r[0]['actuation_time_s']:.6f} s | {r[0]['full_wet_time_s']:.4f} s |")


if __name__ == "__main__":
    main()

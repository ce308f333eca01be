#!/usr/bin/python3
"""Fits grasping::PlanCostModel: non-negative least squares of the per-plan mean time of every row (object,
heuristic, seed) of bench/rstar_seeds.sh runs on the rows' mean step counts, relative error weighted (each
row divided by its time). Prints the costs (µs per step) and each row's modeled/measured time.
Usage: fit_cost.py DIR [DIR ...]"""
import csv, glob, sys
import numpy as np
from scipy.optimize import nnls

steps = ["searches_mean", "heuristic_evaluations_mean", "q1_evaluations_mean", "q1_pruned_mean",
         "screened_mean", "refinements_mean", "code_matches_mean"]
rows = []
for d in sys.argv[1:]:
    for f in sorted(glob.glob(f"{d}/seed*/rstar_table.csv") + glob.glob(f"{d}/table_seed*.csv")):
        rows += [dict(r, file=f) for r in csv.DictReader(open(f))]
X = np.array([[float(r[s]) for s in steps] for r in rows])
t = np.array([1e3 * float(r["time_s_mean"]) for r in rows])  # ms
w = 1 / t
c, _ = nnls(X * w[:, None], t * w)
print("costs (us per step):", ", ".join(f"{s[:-5]} {1e3 * x:.3f}" for s, x in zip(steps, c)))
m = X @ c
ratio = m / t
print(f"rows {len(rows)}: modeled/measured median {np.median(ratio):.3f}, 5-95% {np.percentile(ratio, 5):.3f}-"
      f"{np.percentile(ratio, 95):.3f}, max |log| {np.max(np.abs(np.log(ratio))):.3f}")
for h in sorted(set(r["heuristic"] for r in rows)):
    k = [i for i, r in enumerate(rows) if r["heuristic"] == h]
    print(f"  {h:11}: median {np.median(ratio[k]):.3f}, range {ratio[k].min():.3f}-{ratio[k].max():.3f}")
# The quantity R*'s candidates are chosen by: R*/R per object, modeled against measured.
by = {(r["file"], r["object"], r["heuristic"]): (mm, tt) for r, mm, tt in zip(rows, m, t)}
pairs = [(by[(f, o, h)][0] / by[(f, o, "R")][0], by[(f, o, h)][1] / by[(f, o, "R")][1])
         for (f, o, h) in by if h != "R"]
pm, pt = np.array(pairs).T
print(f"R*/R modeled vs measured ({len(pairs)} pairs): correlation {np.corrcoef(pm, pt)[0, 1]:.3f}, "
      f"median ratio {np.median(pm / pt):.3f}, 5-95% {np.percentile(pm / pt, 5):.3f}-{np.percentile(pm / pt, 95):.3f}")

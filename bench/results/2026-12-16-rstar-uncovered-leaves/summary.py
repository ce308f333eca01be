# Aggregates the runs in this folder: R*/R plan time per object (mean over runs and seeds), fallbacks per
# 100 plans, and R*'s plan time summed over the six objects relative to R's, per seed.
# Run: /usr/bin/python3 summary.py   (from this folder)
import csv, statistics as st
objs = ['rivella', 'box', 'pen', 'jug', 'ball', 'key']
groups = {'0 (before)': ['uncov0', 'uncov0-b', 'uncov0-r0', 'uncov0-r2'],
          '12 (default)': ['uncov12-b', 'uncov12-r0', 'uncov12-r2'], '32': ['uncov32-b'], '6': ['uncov6']}
for name, runs in groups.items():
    for h in ['R*', 'R* adapted']:
        ratio = {o: [] for o in objs}; fb = {o: [] for o in objs}; summed = {s: [] for s in (1, 2, 3)}
        for d in runs:
            for s in (1, 2, 3):
                rows = list(csv.DictReader(open(f'{d}/seed{s}.csv')))
                t = {(r['object'], r['heuristic']): r for r in rows}
                for o in objs:
                    ratio[o].append(float(t[(o, h)]['time_s_mean']) / float(t[(o, 'R')]['time_s_mean']))
                    fb[o].append(int(t[(o, h)]['fell_back']))
                summed[s].append(sum(float(t[(o, h)]['time_s_mean']) for o in objs) /
                                 sum(float(t[(o, 'R')]['time_s_mean']) for o in objs))
        print(f"rstar_max_uncovered_restarts {name}, {h} ({len(runs)} runs x 3 seeds)")
        print('  R*/R time: ' + ', '.join(f"{o} {st.mean(ratio[o]):.3f}" for o in objs))
        print('  fallbacks: ' + ', '.join(f"{o} {st.mean(fb[o]):.1f}" for o in objs))
        print('  summed by seed: ' + ', '.join(f"{st.mean(v):.3f}" for v in summed.values()))

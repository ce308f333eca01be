# Aggregates the runs in this folder: per object, R and R* plan times (ms, mean over runs and seeds), R*/R
# (mean of the per-seed ratios), fallbacks per 100 plans, and R*'s plan time summed over the six objects
# relative to R's, per seed. Run: /usr/bin/python3 summary.py   (from this folder)
import csv, statistics as st
objs = ['rivella', 'box', 'pen', 'jug', 'ball', 'key']
groups = {'table without restart memory (every plan from scratch)': ['mem0-a', 'mem0-b'],
          '--table-restart-memory 0.5 (each row\'s plans share one)': ['mem05-a', 'mem05-b'],
          'w = 5 (d4593f5), from scratch': ['w5-d'],
          'w = 5 (d4593f5), --table-restart-memory 0.5': ['w5mem-a', 'w5mem-b']}
for name, runs in groups.items():
    print(f"{name}, {len(runs)} runs x 3 seeds (1, 2, 3) x 100 plans per object")
    for h in ['R*', 'R* adapted']:
        ratio = {o: [] for o in objs}; fb = {o: [] for o in objs}; summed = {s: [] for s in (1, 2, 3)}
        tr = {o: [] for o in objs}; ts = {o: [] for o in objs}
        for d in runs:
            for s in (1, 2, 3):
                t = {(r['object'], r['heuristic']): r for r in csv.DictReader(open(f'{d}/seed{s}.csv'))}
                for o in objs:
                    a, b = float(t[(o, 'R')]['time_s_mean']), float(t[(o, h)]['time_s_mean'])
                    ratio[o].append(b / a); tr[o].append(1000 * a); ts[o].append(1000 * b)
                    fb[o].append(int(t[(o, h)]['fell_back']))
                summed[s].append(sum(float(t[(o, h)]['time_s_mean']) for o in objs) /
                                 sum(float(t[(o, 'R')]['time_s_mean']) for o in objs))
        print(f"  {h}")
        print('    R ms:      ' + ', '.join(f"{o} {st.mean(tr[o]):.2f}" for o in objs))
        print(f'    {h} ms: ' + ', '.join(f"{o} {st.mean(ts[o]):.2f}" for o in objs))
        print('    R*/R time: ' + ', '.join(f"{o} {st.mean(ratio[o]):.3f}" for o in objs))
        print('    fallbacks: ' + ', '.join(f"{o} {st.mean(fb[o]):.1f}" for o in objs))
        print('    summed by seed: ' + ', '.join(f"{st.mean(v):.3f}" for v in summed.values()))

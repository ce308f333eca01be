# R*/R plan time, R*/R Q1, fallbacks per 100 plans and the summed time ratio per seed, for each weight w of r
# in R*'s input (ForestHeuristicOptions::centroid_distance_weight), means over the runs (a, b, c) and seeds.
# Run: /usr/bin/python3 summary.py 1 3 5 10 30   (from this folder)
import csv, statistics as st, sys
objs = ['rivella', 'box', 'pen', 'jug', 'ball', 'key']
for w in sys.argv[1:]:
    runs = [d for d in (f'cdw{w}-a', f'cdw{w}-b', f'cdw{w}-c') if __import__('os').path.exists(d + '/seed3.csv')]
    for h in ['R*', 'R* adapted']:
        ratio = {o: [] for o in objs}; fb = {o: [] for o in objs}; q = {o: [] for o in objs}; summed = {s: [] for s in (1, 2, 3)}
        for d in runs:
            for s in (1, 2, 3):
                t = {(r['object'], r['heuristic']): r for r in csv.DictReader(open(f'{d}/seed{s}.csv'))}
                for o in objs:
                    ratio[o].append(float(t[(o, h)]['time_s_mean']) / float(t[(o, 'R')]['time_s_mean']))
                    q[o].append(float(t[(o, h)]['q1_mean']) / float(t[(o, 'R')]['q1_mean']))
                    fb[o].append(int(t[(o, h)]['fell_back']))
                summed[s].append(sum(float(t[(o, h)]['time_s_mean']) for o in objs) / sum(float(t[(o, 'R')]['time_s_mean']) for o in objs))
        print(f"centroid_distance_weight {w}, {h}")
        print('  R*/R time: ' + ', '.join(f"{o} {st.mean(ratio[o]):.3f}" for o in objs))
        print('  Q1 ratio:  ' + ', '.join(f"{o} {st.mean(q[o]):.3f}" for o in objs))
        print('  fallbacks: ' + ', '.join(f"{o} {st.mean(fb[o]):.1f}" for o in objs))
        print('  summed by seed: ' + ', '.join(f"{st.mean(v):.3f}" for v in summed.values()))

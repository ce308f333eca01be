#!/usr/bin/python3
"""scikit-learn on the same data as bench_learning (issue 4, deliverable 9).

Run bench_learning first (it writes the data and its own figures to SKLEARN_DATA_DIR, default
/tmp/tipgrasp-sklearn), then:  /usr/bin/python3 bench/compare_sklearn.py [DIR]
Prints, per GMM size m, scikit-learn's GaussianMixture (full covariances, k-means init, n_init 1, tol 1e-3,
max_iter 100, reg_covar 1e-6: the defaults tipgrasp mirrors) against tipgrasp's fit: mean log-likelihood per
sample and the time ratio; and RandomForestRegressor (10 trees, depth 10, min 20 samples to split, all cores)
against tipgrasp's forest: mean configuration error ‖Θ_pred − Θ‖ on the held-out 20% and the time ratio.
"""
import json
import os
import sys
import time

import numpy as np
from sklearn.ensemble import RandomForestRegressor
from sklearn.mixture import GaussianMixture

d = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("SKLEARN_DATA_DIR", "/tmp/tipgrasp-sklearn")
X = np.fromfile(os.path.join(d, "manifold.f64")).reshape(-1, 7)
print(f"data: {X.shape[0]} configurations of dimension {X.shape[1]} (SDH C_free samples)")

for m in (4, 8):
    ours_file = os.path.join(d, f"tipgrasp_gmm_m{m}.json")
    if not os.path.exists(ours_file):
        continue
    ours = json.load(open(ours_file))
    t = time.perf_counter()
    gm = GaussianMixture(n_components=m, covariance_type="full", tol=1e-3, max_iter=100, reg_covar=1e-6,
                         n_init=1, init_params="kmeans", random_state=0).fit(X)
    secs = time.perf_counter() - t
    ll = gm.score(X)
    print(f"GMM m={m}: sklearn {secs:.3f} s, mean loglik {ll:.5f}, {gm.n_iter_} iterations | "
          f"tipgrasp {ours['seconds']:.3f} s, mean loglik {ours['mean_loglik']:.5f}, {ours['iterations']} iterations | "
          f"time ratio sklearn/tipgrasp {secs / ours['seconds']:.2f}, "
          f"loglik difference {100 * (ours['mean_loglik'] - ll) / abs(ll):+.2f}%")

forest_file = os.path.join(d, "tipgrasp_forest.json")
if os.path.exists(forest_file) and os.path.exists(os.path.join(d, "codes.f64")):
    ours = json.load(open(forest_file))
    C = np.fromfile(os.path.join(d, "codes.f64")).reshape(X.shape[0], -1)
    ntr = ours["train"]
    t = time.perf_counter()
    rf = RandomForestRegressor(n_estimators=10, max_depth=10, min_samples_split=20, n_jobs=-1,
                               random_state=0).fit(C[:ntr], X[:ntr])
    secs = time.perf_counter() - t
    err = np.linalg.norm(rf.predict(C[ntr:]) - X[ntr:], axis=1).mean()
    print(f"forest: sklearn {secs:.3f} s, configuration error {err:.4f} rad | tipgrasp {ours['seconds']:.3f} s, "
          f"configuration error {ours['config_error_rad']:.4f} rad | time ratio sklearn/tipgrasp "
          f"{secs / ours['seconds']:.2f}, error ratio tipgrasp/sklearn {ours['config_error_rad'] / err:.3f}")

"""Brute-force NumPy scan of line requirements over pairs of columns (the peer of
`screen suggest`, docs/discovery.md): for each pair, every direction on a fixed grid
(--step degrees over the whole circle) in the pair's standardised plane, the n rows
with the smallest s = cos(t) y' - sin(t) x' included (np.partition), G = the included
rows with metric <= T* (the metric's n-th smallest), RPI = (n + BT - 2 G) / BT.

    discover_numpy.py DUMP.bin N [--pairs P] [--step DEG]

DUMP.bin is bench/discover_dump.cpp's output (the search part). Scans the first P
pairs (in the order (0,1), (0,2), ...; all when P is 0), prints the time per pair, the
time extrapolated to every pair, and the best RPI found."""
import argparse
import itertools
import sys
import time

import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("dump")
ap.add_argument("n", type=int)
ap.add_argument("--pairs", type=int, default=0)
ap.add_argument("--step", type=float, default=1.0)
a = ap.parse_args()

with open(a.dump, "rb") as f:
    rows, cols = np.fromfile(f, dtype="<i8", count=2)
    data = np.fromfile(f, dtype="<f8", count=int(rows * cols)).reshape(int(cols), int(rows))
metric, columns = data[0], data[1:]
ok = ~np.isnan(metric) & ~np.isnan(columns).any(axis=0)
metric, columns = metric[ok], columns[:, ok]
n = a.n
t_star = np.partition(metric, n - 1)[n - 1]
good = metric <= t_star
bt = int(good.sum())
z = (columns - columns.mean(axis=1, keepdims=True)) / columns.std(axis=1, keepdims=True)
pairs = list(itertools.combinations(range(z.shape[0]), 2))
todo = pairs if a.pairs <= 0 else pairs[: a.pairs]
angles = np.deg2rad(np.arange(0.0, 360.0, a.step))
best = (-1, None)
start = time.perf_counter()
for i, j in todo:
    x, y = z[i], z[j]
    for th in angles:
        s = np.cos(th) * y - np.sin(th) * x
        v = np.partition(s, n - 1)[n - 1]
        g = int(np.count_nonzero(good & (s <= v)))
        if g > best[0]:
            best = (g, (i, j, float(np.rad2deg(th))))
elapsed = time.perf_counter() - start
per_pair = elapsed / len(todo)
print(f"rows={z.shape[1]} columns={z.shape[0]} pairs_total={len(pairs)} pairs_scanned={len(todo)} "
      f"angles_per_pair={len(angles)}")
print(f"seconds_per_pair={per_pair:.4f}")
print(f"seconds_all_pairs={per_pair * len(pairs):.1f}")
print(f"best_rpi_scanned={(n + bt - 2 * best[0]) / bt:.4f} best_pair={best[1]}")
sys.exit(0)

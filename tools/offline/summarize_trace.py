#!/usr/bin/env python3
"""What a straight corridor's particle cloud does along its axis, update by update.

Reads doa-offline --trace-updates' updates.csv and the replay's gt.tum (the corridor along the
world x axis, as the simulator's corridors are) and prints, every n-th update, the truth's x
(from the start) and, relative to it, the centroids of p_u, p_z and the kept poses, the best
particle and its rank in the cloud along x (0 = rearmost), the kept cloud's spread and the
matcher's slide (mean ± deviation over the particles of p_u.x - p_z.x); then the run's means.
docs/experiments/2026-12-22-fusion-and-speed.md, section 1, is what it was written for.

usage: tools/offline/summarize_trace.py OUT_DIR GT.tum [ROWS]
"""
import sys

import numpy as np


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out_dir, gt_path = sys.argv[1], sys.argv[2]
    rows_wanted = int(sys.argv[3]) if len(sys.argv) > 3 else 12
    gt = np.loadtxt(gt_path)
    rows = np.genfromtxt(f"{out_dir}/updates.csv", delimiter=",", names=True)
    n = int(rows["update"].max()) + 1

    def per(name):
        return rows[name].reshape(n, -1)

    ux, zx, kx, best = per("u_x"), per("z_x"), per("kept_x"), per("best")
    resampled = per("resampled")[:, 0]
    truth_x = np.interp(per("t")[:, 0], gt[:, 0], gt[:, 1] - gt[0, 1])
    best_index = best.argmax(axis=1)
    best_x = kx[np.arange(n), best_index]
    slide = ux - zx
    rank = np.array([(kx[i] < best_x[i]).sum() for i in range(n)])
    for i in sorted(set(list(range(0, n, max(n // rows_wanted, 1))) + [n - 1])):
        print(f"update {i:5d} truth {truth_x[i]:7.3f}  g_u {ux[i].mean() - truth_x[i]:+7.3f}"
              f"  g_z {zx[i].mean() - truth_x[i]:+7.3f}  kept {kx[i].mean() - truth_x[i]:+7.3f}"
              f"  best {best_x[i] - truth_x[i]:+7.3f} (rank {rank[i]:2d})"
              f"  spread {kx[i].std():.3f}  slide {100 * slide[i].mean():5.2f}"
              f" ± {100 * slide[i].std():4.2f} cm")
    print(f"mean slide {100 * slide.mean():.2f} cm, mean per-particle deviation "
          f"{100 * slide.std(axis=1).mean():.2f} cm, resamples {int(resampled.sum())}, "
          f"mean rank of the best particle {rank.mean():.1f} of {kx.shape[1]}")


if __name__ == "__main__":
    main()

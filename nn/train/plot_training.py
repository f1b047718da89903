#!/usr/bin/python3
"""Reward curve of a doa-train run: RUN_DIR/episodes.csv -> RUN_DIR/reward-curve.png.

Usage: plot_training.py RUN_DIR [OUT.png] [--title TEXT]
Top: mean reward per step of every episode (dots, by stage) and its 20-episode moving average.
Middle: mean a per episode in degenerate-labelled and in feature-rich episodes.
Bottom: detection success ratio (a > 0.75 vs the label) per episode.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def moving_average(values, window=20):
    out, acc = [], []
    for v in values:
        acc.append(v)
        if len(acc) > window:
            acc.pop(0)
        out.append(sum(acc) / len(acc))
    return out


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    run_dir = argv[1]
    out = run_dir + "/reward-curve.png"
    title = "doa-train: " + run_dir
    rest = argv[2:]
    if rest and not rest[0].startswith("--"):
        out = rest.pop(0)
    if len(rest) >= 2 and rest[0] == "--title":
        title = rest[1]
    with open(run_dir + "/episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print("no episodes yet", file=sys.stderr)
        return 1
    episode = [int(r["episode"]) for r in rows]
    reward = [float(r["mean_reward"]) for r in rows]
    stage = [int(r["stage"]) for r in rows]
    mean_a = [float(r["mean_a"]) for r in rows]
    degenerate = [float(r["degenerate_fraction"]) > 0.5 for r in rows]
    detection = [float(r["detection_ratio"]) for r in rows]

    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    colours = {1: "tab:blue", 2: "tab:orange", 3: "tab:green"}
    for s in sorted(set(stage)):
        xs = [e for e, st in zip(episode, stage) if st == s]
        ys = [r for r, st in zip(reward, stage) if st == s]
        axes[0].scatter(xs, ys, s=6, alpha=0.35, color=colours.get(s, "grey"),
                        label="stage %d episodes" % s)
    axes[0].plot(episode, moving_average(reward), color="black", linewidth=1.5,
                 label="moving average (20)")
    axes[0].set_ylabel("mean reward per step")
    axes[0].legend(loc="lower right", fontsize=8)
    axes[0].set_title(title)
    for flag, name, colour in ((True, "degenerate scenes", "tab:red"),
                               (False, "feature-rich scenes", "tab:green")):
        xs = [e for e, d in zip(episode, degenerate) if d == flag]
        ys = [a for a, d in zip(mean_a, degenerate) if d == flag]
        if xs:
            axes[1].plot(xs, moving_average(ys, 10), color=colour, label=name)
            axes[1].scatter(xs, ys, s=5, alpha=0.3, color=colour)
    axes[1].axhline(0.75, color="grey", linestyle="--", linewidth=0.8)
    axes[1].set_ylabel("mean a per episode")
    axes[1].set_ylim(-0.02, 1.02)
    axes[1].legend(loc="center right", fontsize=8)
    axes[2].plot(episode, moving_average(detection), color="tab:purple")
    axes[2].scatter(episode, detection, s=5, alpha=0.3, color="tab:purple")
    axes[2].set_ylabel("detection ratio (a > 0.75)")
    axes[2].set_ylim(-0.02, 1.02)
    axes[2].set_xlabel("episode")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

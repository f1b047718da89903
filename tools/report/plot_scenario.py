#!/usr/bin/python3
"""Draws a scenario: its world, the true path of a simulated run coloured by the ground-truth
degeneracy label (red = degenerate), the waypoints and the named regions.

usage: plot_scenario.py SCENARIO.toml REPLAY_DIR OUT.png"""

import sys
import tomllib

import doa_plots  # selects the Agg backend before pyplot loads
import matplotlib
import matplotlib.pyplot as plt
import matplotlib.transforms



def main(scenario_path, replay_dir, out_path):
    with open(scenario_path, "rb") as f:
        scenario = tomllib.load(f)
    meta = doa_plots.read_meta(f"{replay_dir}/meta.txt")
    segments, circles = doa_plots.read_world(meta["world_file"])
    gt = doa_plots.read_tum(f"{replay_dir}/gt.tum")
    labels = doa_plots.read_csv(f"{replay_dir}/labels.csv")

    fig, ax = plt.subplots(figsize=(10, 6))
    doa_plots.draw_world(ax, segments, circles)
    for region in scenario.get("region", []):
        (x0, y0), (x1, y1) = region["min"], region["max"]
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=True, alpha=0.12,
                                   color="tab:blue"))
        ax.text(x0, y1, " " + region["name"], fontsize=7, color="tab:blue", va="bottom")
    # Colour the true path by the label of the nearest revolution in time.
    label_times = [float(r["stamp_s"]) for r in labels]
    label_flags = [r["degenerate"] == "1" for r in labels]
    k = 0
    xs = {True: [], False: []}
    for t, x, y, _yaw in gt[::5]:
        while k + 1 < len(label_times) and label_times[k + 1] <= t:
            k += 1
        flag = label_flags[k] if label_flags else False
        xs[flag].append((x, y))
    for flag, color, name in ((False, "tab:green", "not degenerate"), (True, "tab:red",
                                                                         "degenerate")):
        if xs[flag]:
            px, py = zip(*xs[flag])
            ax.scatter(px, py, s=4, color=color, label=f"true path, {name}")
    wx, wy = zip(*scenario["route"]["waypoints"])
    ax.plot(wx, wy, "x", color="tab:orange", markersize=6, label="waypoints")
    ax.plot(gt[0][1], gt[0][2], "o", color="black", markersize=5, label="start")
    degenerate = sum(label_flags)
    ax.set_title(f"{meta['scenario']}: {meta['description']}\n"
                 f"route {float(meta['route_length_m']):.0f} m, "
                 f"{float(meta['duration_s']):.0f} s, {len(labels)} scans, "
                 f"{100.0 * degenerate / max(1, len(labels)):.0f} % labelled degenerate "
                 f"(eigen ratio < {float(meta['label_eigen_ratio_threshold']):g})", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    # Below the x label whatever the aspect ratio: 30 points under the axes.
    below = matplotlib.transforms.offset_copy(ax.transAxes, fig=fig, y=-30, units="points")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=below, ncol=4,
              fontsize=7, frameon=False)
    ax.grid(True, linewidth=0.3)
    doa_plots.save(fig, out_path)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])

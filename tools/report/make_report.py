#!/usr/bin/python3
"""Evaluation report of simulated runs: Markdown tables (ATE, RPE, detection ratio, filter cost)
and PNG plots per run — the trajectories over the true world, the error over time and the
degeneracy factor over time with the ground-truth degenerate periods shaded (the paper's Fig. 6),
and the filter's map with its trajectory.

usage: make_report.py --out DIR [--title TEXT] --run SCENARIO METHOD REPLAY_DIR RESULT_DIR ...

RESULT_DIR holds what tools/demo/run-demo (or the same commands by hand) writes there:
trajectory.tum, factor.csv, map.png + map.yaml (doa-offline), ate.txt and errors.csv
(`doa-eval ate --errors-out`), offline.txt (doa-offline's stdout) and, optionally,
detection.txt (`doa-eval detection`). REPLAY_DIR is the doa-sim replay folder; an
`odometry` folder beside it with ate.txt and errors.csv (doa-sim odometry, then doa-eval ate on
its odometry.tum) adds an "odometry only" row and curve."""

import argparse
import os

import doa_plots  # selects the Agg backend before pyplot loads
import matplotlib.pyplot as plt



def last_line_values(path):
    """key=value pairs of a tool's output, later lines winning ({} when the file is absent);
    the tools' machine-readable summary is their last line."""
    values = {}
    if not os.path.exists(path):
        return values
    with open(path) as f:
        for line in f:
            words = line.split()
            if words and all("=" in w for w in words):
                values.update(w.split("=", 1) for w in words)
    return values


def read_map_yaml(path):
    values = {}
    with open(path) as f:
        for line in f:
            if ":" in line:
                key, value = line.split(":", 1)
                values[key.strip()] = value.strip()
    origin = [float(v) for v in values["origin"].strip("[]").split(",")]
    return float(values["resolution"]), origin


def shade(ax, spans, label=True):
    for i, (t0, t1) in enumerate(spans):
        ax.axvspan(t0, t1, color="tab:red", alpha=0.15, linewidth=0,
                   label="ground truth: degenerate" if label and i == 0 else None)


class Run:
    def __init__(self, scenario, method, replay, result):
        self.scenario, self.method, self.replay, self.result = scenario, method, replay, result
        self.meta = doa_plots.read_meta(f"{replay}/meta.txt")
        self.gt = doa_plots.read_tum(f"{replay}/gt.tum")
        self.labels = doa_plots.read_csv(f"{replay}/labels.csv")
        self.t0 = self.gt[0][0]
        self.spans = [(a - self.t0, b - self.t0) for a, b in doa_plots.degenerate_spans(self.labels)]
        self.ate = last_line_values(f"{result}/ate.txt")
        self.offline = last_line_values(f"{result}/offline.txt")
        self.detection = last_line_values(f"{result}/detection.txt")
        self.odometry_dir = os.path.join(os.path.dirname(os.path.abspath(replay)), "odometry")
        self.odometry_ate = last_line_values(f"{self.odometry_dir}/ate.txt")
        self.errors = (doa_plots.read_csv(f"{result}/errors.csv")
                       if os.path.exists(f"{result}/errors.csv") else [])
        self.factor = (doa_plots.read_csv(f"{result}/factor.csv")
                       if os.path.exists(f"{result}/factor.csv") else [])
        self.stem = f"{scenario}-{method}"
        if method == "off":
            self.method = "off (GMapping)"

    def plot_trajectory(self, out_dir):
        segments, circles = doa_plots.read_world(self.meta["world_file"])
        fig, ax = plt.subplots(figsize=(10, 6))
        doa_plots.draw_world(ax, segments, circles, color="0.55")
        ax.plot([p[1] for p in self.gt], [p[2] for p in self.gt], color="black", linewidth=1.2,
                label="ground truth")
        if self.errors:
            ax.plot([float(r["x_est"]) for r in self.errors],
                    [float(r["y_est"]) for r in self.errors], color="tab:blue", linewidth=1.0,
                    label=f"{self.method} (shared start)")
        odom_errors = f"{self.odometry_dir}/errors.csv"
        if os.path.exists(odom_errors):
            rows = doa_plots.read_csv(odom_errors)
            ax.plot([float(r["x_est"]) for r in rows], [float(r["y_est"]) for r in rows],
                    color="tab:gray", linewidth=0.8, linestyle="--", label="odometry")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(True, linewidth=0.3)
        ax.legend(loc="best", fontsize=8)
        ax.set_title(f"{self.scenario}, {self.method}: trajectories over the true world "
                     f"(ATE {float(self.ate.get('ate_rmse_m', 'nan')):.3f} m)", fontsize=10)
        doa_plots.save(fig, f"{out_dir}/{self.stem}-trajectory.png")

    def plot_error(self, out_dir):
        if not self.errors:
            return
        t = [float(r["t"]) - self.t0 for r in self.errors]
        ex = [abs(float(r["x_est"]) - float(r["x_gt"])) for r in self.errors]
        ey = [abs(float(r["y_est"]) - float(r["y_gt"])) for r in self.errors]
        fig, ax = plt.subplots(figsize=(10, 3.5))
        shade(ax, self.spans)
        ax.plot(t, [float(r["err_m"]) for r in self.errors], color="black", linewidth=1.0,
                label="|error| (shared start)")
        ax.plot(t, ex, color="tab:blue", linewidth=0.8, label="|x error|")
        ax.plot(t, ey, color="tab:orange", linewidth=0.8, label="|y error|")
        ax.plot(t, [float(r["err_aligned_m"]) for r in self.errors], color="tab:green",
                linewidth=0.8, linestyle="--", label="|error| (SE(2) aligned)")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("position error [m]")
        ax.grid(True, linewidth=0.3)
        ax.legend(loc="upper left", fontsize=8)
        ax.set_title(f"{self.scenario}, {self.method}: error over time", fontsize=10)
        doa_plots.save(fig, f"{out_dir}/{self.stem}-error.png")

    def plot_factor(self, out_dir):
        fig, ax = plt.subplots(figsize=(10, 3.0))
        shade(ax, self.spans)
        if self.factor:
            ax.plot([float(r["t"]) - self.t0 for r in self.factor],
                    [float(r["a"]) for r in self.factor], color="tab:blue", linewidth=1.0,
                    label=f"factor a ({self.method})")
        ax.axhline(0.75, color="tab:red", linewidth=0.8, linestyle=":", label="threshold 0.75")
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("degeneracy factor a")
        ax.grid(True, linewidth=0.3)
        ax.legend(loc="upper left", fontsize=8)
        ratio = self.detection.get("detection_ratio")
        ax.set_title(f"{self.scenario}, {self.method}: degeneracy factor"
                     + (f" (detection ratio {float(ratio):.2f})" if ratio else ""), fontsize=10)
        doa_plots.save(fig, f"{out_dir}/{self.stem}-factor.png")

    def plot_map(self, out_dir):
        map_png, map_yaml = f"{self.result}/map.png", f"{self.result}/map.yaml"
        if not (os.path.exists(map_png) and os.path.exists(map_yaml)):
            return
        resolution, origin = read_map_yaml(map_yaml)
        image = plt.imread(map_png)
        h, w = image.shape[:2]
        extent = [origin[0], origin[0] + w * resolution, origin[1], origin[1] + h * resolution]
        fig, ax = plt.subplots(figsize=(10, 6))
        ax.imshow(image, cmap="gray", extent=extent, origin="upper", interpolation="nearest")
        trajectory = doa_plots.read_tum(f"{self.result}/trajectory.tum")
        xs, ys = [p[1] for p in trajectory], [p[2] for p in trajectory]
        ax.plot(xs, ys, color="tab:blue", linewidth=1.0, label=f"{self.method} trajectory")
        margin = 3.0
        ax.set_xlim(min(xs) - margin - 10, max(xs) + margin + 10)
        ax.set_ylim(min(ys) - margin - 5, max(ys) + margin + 5)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m] (map frame)")
        ax.set_ylabel("y [m]")
        ax.legend(loc="best", fontsize=8)
        ax.set_title(f"{self.scenario}, {self.method}: the filter's map", fontsize=10)
        doa_plots.save(fig, f"{out_dir}/{self.stem}-map.png")


def fmt(values, key, digits=3):
    return f"{float(values[key]):.{digits}f}" if key in values else "–"


def ate_table(runs):
    lines = ["| scenario | method | ATE RMSE [m] | ATE aligned [m] | max \\|x\\| [m] | "
             "max \\|y\\| [m] | RPE 1 m [m] | updates | CPU ms/update p50 |",
             "|---|---|---|---|---|---|---|---|---|"]
    seen_odometry = set()
    for run in runs:
        if run.odometry_ate and run.scenario not in seen_odometry:
            seen_odometry.add(run.scenario)
            o = run.odometry_ate
            lines.append(f"| {run.scenario} | odometry only | {fmt(o, 'ate_rmse_m')} | "
                         f"{fmt(o, 'ate_aligned_rmse_m')} | {fmt(o, 'max_x_m')} | "
                         f"{fmt(o, 'max_y_m')} | {fmt(o, 'rpe_1m_m')} | – | – |")
        a = run.ate
        lines.append(f"| {run.scenario} | {run.method} | {fmt(a, 'ate_rmse_m')} | "
                     f"{fmt(a, 'ate_aligned_rmse_m')} | {fmt(a, 'max_x_m')} | "
                     f"{fmt(a, 'max_y_m')} | {fmt(a, 'rpe_1m_m')} | "
                     f"{run.offline.get('updates', '–')} | "
                     f"{fmt(run.offline, 'cpu_ms_per_update_p50', 1)} |")
    return "\n".join(lines)


def detection_table(runs):
    rows = [r for r in runs if r.detection]
    if not rows:
        return ""
    lines = ["| scenario | method | detection ratio | TP | TN | FP | FN |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        d = r.detection
        lines.append(f"| {r.scenario} | {r.method} | {fmt(d, 'detection_ratio')} | "
                     f"{d.get('true_positive')} | {d.get('true_negative')} | "
                     f"{d.get('false_positive')} | {d.get('false_negative')} |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--title", default="doa-slam evaluation on simulated scenarios")
    parser.add_argument("--run", nargs=4, action="append", required=True,
                        metavar=("SCENARIO", "METHOD", "REPLAY_DIR", "RESULT_DIR"))
    args = parser.parse_args()
    runs = [Run(*r) for r in args.run]
    os.makedirs(args.out, exist_ok=True)
    for run in runs:
        run.plot_trajectory(args.out)
        run.plot_error(args.out)
        run.plot_factor(args.out)
        run.plot_map(args.out)
    table = ate_table(runs)
    detection = detection_table(runs)
    md = [f"# {args.title}", "",
          "ATE: shared start (the estimate's first pose put on the ground truth) and SE(2)-aligned "
          "(Umeyama); max |x|, |y| of the shared-start error; RPE RMSE over 1 m of path "
          "(tools/eval/ate_metric.h). Ground truth and replays from doa-sim (sim/README.md).", "",
          table, ""]
    if detection:
        md += ["Detection success ratio (a > 0.75 against the ground-truth label):", "",
               detection, ""]
    for run in runs:
        md += [f"## {run.scenario}, {run.method}", "",
               f"{run.meta.get('description', '')}: route {float(run.meta['route_length_m']):.0f} m, "
               f"{float(run.meta['duration_s']):.0f} s, {run.meta['scans']} scans, "
               f"{run.meta['degenerate_scans']} labelled degenerate.", ""]
        for kind in ("trajectory", "error", "factor", "map"):
            if os.path.exists(f"{args.out}/{run.stem}-{kind}.png"):
                md.append(f"![{kind}]({run.stem}-{kind}.png)")
        md.append("")
    with open(f"{args.out}/report.md", "w") as f:
        f.write("\n".join(md))
    print(table)
    if detection:
        print()
        print(detection)


if __name__ == "__main__":
    main()

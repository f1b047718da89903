"""Shared readers and drawing helpers for the doa-slam report scripts (matplotlib, Debian's
/usr/bin/python3 with python3-matplotlib). Formats: sim/README.md (world files),
docs/replay-format.md (gt.tum, labels.csv, meta.txt), TUM trajectories, factor.csv."""

import math
import os

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402


def read_world(path):
    """Returns (segments, circles): [((x1, y1), (x2, y2))], [(cx, cy, r)]."""
    segments, circles = [], []
    with open(path) as f:
        for line_number, line in enumerate(f, 1):
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            kind, n = words[0], [float(w) for w in words[1:]]
            if kind == "wall":
                segments.append(((n[0], n[1]), (n[2], n[3])))
            elif kind in ("polyline", "polygon"):
                pts = list(zip(n[0::2], n[1::2]))
                segments += list(zip(pts, pts[1:]))
                if kind == "polygon":
                    segments.append((pts[-1], pts[0]))
            elif kind == "box":
                cx, cy, w, h = n[:4]
                yaw = math.radians(n[4]) if len(n) > 4 else 0.0
                c, s = math.cos(yaw), math.sin(yaw)
                corners = [(cx + c * dx - s * dy, cy + s * dx + c * dy)
                           for dx, dy in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2),
                                          (-w / 2, h / 2))]
                segments += [(corners[i], corners[(i + 1) % 4]) for i in range(4)]
            elif kind == "circle":
                circles.append((n[0], n[1], n[2]))
            else:
                raise ValueError(f"{path}:{line_number}: unknown element '{kind}'")
    return segments, circles


def read_tum(path):
    """Returns [(t, x, y, yaw)]."""
    poses = []
    with open(path) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            t, x, y, _z, qx, qy, qz, qw = (float(v) for v in line.split()[:8])
            yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
            poses.append((t, x, y, yaw))
    return poses


def read_csv(path):
    """Returns the rows of a CSV with a header line as dicts of strings."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        return [dict(zip(header, line.strip().split(","))) for line in f if line.strip()]


def read_meta(path):
    meta = {}
    with open(path) as f:
        for line in f:
            if "=" in line and not line.startswith("#"):
                key, value = line.rstrip("\n").split("=", 1)
                meta[key] = value
    return meta


def draw_world(ax, segments, circles, color="0.2"):
    for (x1, y1), (x2, y2) in segments:
        ax.plot([x1, x2], [y1, y2], color=color, linewidth=1.0, solid_capstyle="round")
    for cx, cy, r in circles:
        ax.add_patch(plt.Circle((cx, cy), r, fill=False, color=color, linewidth=1.0))


def degenerate_spans(label_rows):
    """[(t_begin, t_end)] of consecutive degenerate revolutions."""
    spans, start, last = [], None, None
    for row in label_rows:
        t, degenerate = float(row["stamp_s"]), row["degenerate"] == "1"
        if degenerate and start is None:
            start = t
        if not degenerate and start is not None:
            spans.append((start, last))
            start = None
        last = t
    if start is not None:
        spans.append((start, last))
    return spans


def save(fig, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)

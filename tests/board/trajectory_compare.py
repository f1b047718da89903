"""Compares two planar TUM trajectories (`t x y z qx qy qz qw`, t in seconds) that live in the
same map frame: the board's doa-slamd run against the native doa-offline run of the same replay.

No alignment is applied: both filters start at the same pose from the same first scan, so any
rotation or offset between them is a real difference. Each pose of the tested trajectory is
compared with the reference interpolated at its stamp (linear in x, y; shortest arc in yaw);
poses outside the reference's time span are counted, not compared.
"""

import math


def read_tum(path):
    poses = []
    with open(path, encoding="utf-8") as handle:
        for number, line in enumerate(handle, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            fields = line.split()
            if len(fields) != 8:
                raise ValueError(f"{path}:{number}: expected 8 fields, got {len(fields)}")
            t, x, y, _, qx, qy, qz, qw = (float(v) for v in fields)
            # Planar pose: yaw of the rotation about z (projecting away any roll/pitch).
            yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
            poses.append((t, x, y, yaw))
    poses.sort()
    return poses


def shift(poses, offset_s):
    return [(t + offset_s, x, y, yaw) for t, x, y, yaw in poses]


def anchor(poses, start):
    """Map-frame poses (the filter starts at the origin) expressed in the world frame of a
    ground truth that starts at `start` = (x, y, yaw): start ⊕ pose."""
    sx, sy, syaw = start
    c, s = math.cos(syaw), math.sin(syaw)
    return [(t, sx + c * x - s * y, sy + s * x + c * y, _wrap(syaw + yaw)) for t, x, y, yaw in poses]


def _wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


def _interpolate(reference, t, cursor):
    while cursor + 1 < len(reference) and reference[cursor + 1][0] < t:
        cursor += 1
    t0, x0, y0, a0 = reference[cursor]
    t1, x1, y1, a1 = reference[min(cursor + 1, len(reference) - 1)]
    f = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
    return (x0 + f * (x1 - x0), y0 + f * (y1 - y0), _wrap(a0 + f * _wrap(a1 - a0))), cursor


def compare(tested, reference):
    """Returns a dict of the position/yaw differences of `tested` against `reference`."""
    if len(reference) < 2 or not tested:
        raise ValueError("need at least two reference poses and one tested pose")
    start, end = reference[0][0], reference[-1][0]
    cursor = 0
    squares = 0.0
    max_xy = 0.0
    max_yaw = 0.0
    compared = outside = 0
    final_m = 0.0
    for t, x, y, yaw in tested:
        if t < start or t > end:
            outside += 1
            continue
        (rx, ry, ryaw), cursor = _interpolate(reference, t, cursor)
        d2 = (x - rx) ** 2 + (y - ry) ** 2
        squares += d2
        max_xy = max(max_xy, math.sqrt(d2))
        max_yaw = max(max_yaw, abs(_wrap(yaw - ryaw)))
        final_m = math.sqrt(d2)
        compared += 1
    if compared == 0:
        raise ValueError("no tested pose lies within the reference's time span")
    path_length = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(reference, reference[1:]))
    return {
        "compared": compared,
        "outside": outside,
        "rmse_m": math.sqrt(squares / compared),
        "max_m": max_xy,
        "max_yaw_deg": math.degrees(max_yaw),
        "final_m": final_m,
        "reference_length_m": path_length,
    }

#!/usr/bin/env python3
"""The resume figure (issue 23 item 1) on a simulated scenario: doa-slamd plays a replay, is
SIGKILLed once a resume state past --kill-after-s of the drive is saved, and is restarted on the
rest of the drive from that saved moment (the robot stood still while the daemon was down); its
trajectory is compared pose for pose (same scans, same stamps) with an uninterrupted run's, and
with a restart that starts over (resume = false). Config: the shipped one with DOA on (as the
soak). Prints the figures daemon/README.md quotes.
"""

import argparse
import math
import os
import shutil
import signal
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(REPO, "tests", "board"))
import soak  # noqa: E402
import trajectory_compare  # noqa: E402


def resume_stamp_ns(path):
    with open(path, "rb") as handle:
        header = handle.read(80)
    return struct.unpack_from("<q", header, 48)[0]


def cut_rest(src, dst, from_ns):
    """The replay from the first lidar packet after from_ns on (the odometer counts on)."""
    os.makedirs(dst)
    packets = []
    with open(os.path.join(src, "m10p.index"), encoding="utf-8") as handle:
        for line in handle:
            if line.strip() and not line.startswith("#"):
                offset, stamp = map(int, line.split())
                packets.append((offset, stamp))
    kept = [(o, s) for o, s in packets if s > from_ns + 90_000_000]
    with open(os.path.join(src, "m10p.bin"), "rb") as handle:
        data = handle.read()
    base = kept[0][0]
    with open(os.path.join(dst, "m10p.bin"), "wb") as handle:
        handle.write(data[base:])
    with open(os.path.join(dst, "m10p.index"), "w", encoding="utf-8") as handle:
        handle.write("# offset_bytes stamp_ns\n")
        handle.writelines(f"{o - base} {s}\n" for o, s in kept)
    with open(os.path.join(src, "odom.candump"), encoding="utf-8") as handle, \
            open(os.path.join(dst, "odom.candump"), "w", encoding="utf-8") as out:
        for line in handle:
            stamp = float(line.split(")")[0].strip(" ("))
            if stamp * 1e9 >= from_ns - 100_000_000:
                out.write(line)
    shutil.copy(os.path.join(src, "meta.txt"), os.path.join(dst, "meta.txt"))


def daemon(build, replay, out, config, fast, extra=()):
    cmd = [os.path.join(build, "bin", "doa-slamd"), "--replay", replay, "--out", out,
           "--config", config, "--log-level", "warn"] + (["--as-fast-as-possible"] if fast else [])
    return subprocess.Popen(cmd + list(extra))


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default=os.path.join(REPO, "build", "release"))
    parser.add_argument("--scenario", default="eval-office")
    parser.add_argument("--seed", type=int, default=42)
    parser.add_argument("--kill-after-s", type=float, default=100.0)
    parser.add_argument("--work", default=os.path.join(REPO, "build", "resume-figure"))
    parser.add_argument("--set", action="append", default=None,
                        help=f"config override (default: {' '.join(soak.DEFAULT_SET)})")
    args = parser.parse_args()
    if os.path.isdir(args.work):
        shutil.rmtree(args.work)
    os.makedirs(args.work)
    whole = os.path.join(args.work, "whole")
    subprocess.run([os.path.join(args.build, "bin", "doa-sim"), "run", "--scenario", args.scenario,
                    "--out", whole, "--seed", str(args.seed), "--quiet"], check=True)
    config = os.path.join(args.work, "doa-slamd.toml")
    soak.soak_config(config, soak.DEFAULT_SET if args.set is None else args.set)
    # Saves every 2 s, so the kill lands at most 2 s after a save.
    with open(config, encoding="utf-8") as handle:
        text = handle.read().replace("map_save_period_s = 30.0", "map_save_period_s = 2.0")
    with open(config, "w", encoding="utf-8") as handle:
        handle.write(text)
    ref_out = os.path.join(args.work, "reference")
    if daemon(args.build, whole, ref_out, config, True).wait() != 0:
        sys.exit("the uninterrupted run failed")
    reference = trajectory_compare.read_tum(os.path.join(ref_out, "latest", "trajectory.tum"))

    out = os.path.join(args.work, "out")
    first = daemon(args.build, whole, out, config, False)
    state = os.path.join(out, "runs", "000001", "resume.state")
    with open(os.path.join(whole, "m10p.index"), encoding="utf-8") as handle:
        first_ns = next(int(l.split()[1]) for l in handle if l.strip() and not l.startswith("#"))
    while first.poll() is None:
        if os.path.exists(state) and resume_stamp_ns(state) - first_ns > args.kill_after_s * 1e9:
            break
        time.sleep(0.05)
    first.send_signal(signal.SIGKILL)
    first.wait()
    cut_ns = resume_stamp_ns(state)
    rest = os.path.join(args.work, "rest")
    cut_rest(whole, rest, cut_ns)
    if daemon(args.build, rest, out, config, True).wait() != 0:
        sys.exit("the resumed run failed")
    resumed = trajectory_compare.read_tum(os.path.join(out, "runs", "000002", "trajectory.tum"))
    fresh_out = os.path.join(args.work, "fresh")
    with open(config, encoding="utf-8") as handle:
        fresh_config = handle.read().replace("resume = true", "resume = false")
    fresh_path = os.path.join(args.work, "fresh.toml")
    with open(fresh_path, "w", encoding="utf-8") as handle:
        handle.write(fresh_config)
    if daemon(args.build, rest, fresh_out, fresh_path, True).wait() != 0:
        sys.exit("the fresh run failed")
    over = trajectory_compare.read_tum(os.path.join(fresh_out, "latest", "trajectory.tum"))

    def diff(tested):
        ref = {round(t, 6): (x, y) for t, x, y, *_ in reference}
        errors = [math.hypot(x - ref[round(t, 6)][0], y - ref[round(t, 6)][1])
                  for t, x, y, *_ in tested if round(t, 6) in ref]
        return (len(errors), math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else float("nan"),
                max(errors) if errors else float("nan"), errors[-1] if errors else float("nan"))

    n, rms, mx, final = diff(resumed)
    n2, rms2, mx2, final2 = diff(over)
    print(f"resume-figure: {args.scenario} seed {args.seed}, killed at {(cut_ns - first_ns) * 1e-9:.1f} s "
          f"of {(reference[-1][0] - reference[0][0]):.0f} s; resumed vs uninterrupted: {n} poses, rms "
          f"{rms:.4f} m, max {mx:.4f} m, final {final:.4f} m; started over: rms {rms2:.3f} m, max "
          f"{mx2:.3f} m, final {final2:.3f} m")


if __name__ == "__main__":
    main()

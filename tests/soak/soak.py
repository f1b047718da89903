#!/usr/bin/env python3
"""The daemon's soak (issue 23): minutes of simulated driving through doa-slamd with DOA on while a
client polls `status` and another follows the pose stream; RSS, update latency and drops tracked.

The drive: the eval-office route (a closed loop, ~4 min a lap) driven lap after lap, simulated by
doa-sim into one replay folder, played by `doa-slamd --replay` at real-time pace. The config is the
shipped config/doa-slamd.toml with DOA on ([doa] source = "network", nn/models/doa-agent.doaw) and
the overrides below (beam decimation, so that today's filter keeps up under a sanitizer; say so
when quoting a figure). Verdicts: the daemon exits 0 (and, built with a sanitizer, reports
nothing), no scan or odometry sample lost to a full queue, the RSS slope after warm-up below
--max-rss-slope-mb-per-h, every 5-minute window's p99 update latency within --max-p99-ratio of the
first full window's. Prints one line per window and a summary; writes soak.json in --work.
"""

import argparse
import json
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
# The shipped [slam] (the operating point keeps up in real time under ASan too).
DEFAULT_SET = []


def log(message):
    print(f"soak: {message}", flush=True)


def laps_scenario(minutes, out_path):
    """eval-office's route repeated until it lasts `minutes` (the route is a closed loop)."""
    source = os.path.join(REPO, "sim", "scenarios", "eval-office.toml")
    with open(source, encoding="utf-8") as handle:
        text = handle.read()
    match = re.search(r"waypoints = \[(.*?)\]\nspeed_mps", text, re.S)
    points = re.findall(r"\[([-0-9.]+), ([-0-9.]+)\]", match.group(1))
    lap_s = 200.0  # one lap is 213 s: round up generously, the replay is cut to `minutes`
    laps = max(1, math.ceil(minutes * 60.0 / lap_s))
    route = list(points)
    for _ in range(laps - 1):
        route += points[1:]  # the loop closes on its first point
    body = ", ".join(f"[{x}, {y}]" for x, y in route)
    text = text.replace(match.group(0), f"waypoints = [{body}]\nspeed_mps")
    text = text.replace('world = "../worlds/office.world"',
                        f'world = "{os.path.join(REPO, "sim", "worlds", "office.world")}"')
    with open(out_path, "w", encoding="utf-8") as handle:
        handle.write(f"# soak: eval-office's route x{laps} (tests/soak/soak.py)\n" + text)
    return laps


def soak_config(out_path, overrides):
    """The shipped config with DOA on and `overrides` ("table.key=value" or "table.sub.key=v")."""
    sys.path.insert(0, os.path.join(REPO, "tests", "board"))
    import hil  # noqa: E402  (board_config: the shipped file with keys replaced line by line)
    with open(os.path.join(REPO, "config", "doa-slamd.toml"), encoding="utf-8") as handle:
        shipped = handle.read()
    keys = {("doa", "source"): '"network"',
            ("doa", "weights"): f'"{os.path.join(REPO, "nn", "models", "doa-agent.doaw")}"',
            ("realtime", "mlockall"): "false"}
    for item in overrides:
        dotted, _, value = item.partition("=")
        table, _, key = dotted.rpartition(".")
        keys[(table, key)] = value
    with open(out_path, "w", encoding="utf-8") as handle:
        handle.write(hil.board_config(shipped, keys))


class Client:
    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(10.0)
        self.sock.connect(path)
        self.buffer = b""

    def line(self):
        while b"\n" not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("daemon closed the connection")
            self.buffer += chunk
        line, _, self.buffer = self.buffer.partition(b"\n")
        return line.decode()

    def request(self, command):
        self.sock.sendall(command.encode() + b"\n")
        return self.line()


def fields(line):
    return dict(t.split("=", 1) for t in line.split()[1:] if "=" in t)


def rss_mb(pid):
    with open(f"/proc/{pid}/status", encoding="ascii") as handle:
        for line in handle:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def percentile(values, q):
    ordered = sorted(values)
    if not ordered:
        return float("nan")
    return ordered[min(len(ordered) - 1, int(math.ceil(q * len(ordered))) - 1)]


def slope_per_hour(points):
    """Least-squares slope of (t_s, mb) points, MB per hour."""
    if len(points) < 3:
        return float("nan")
    n = len(points)
    mt = sum(t for t, _ in points) / n
    mv = sum(v for _, v in points) / n
    var = sum((t - mt) ** 2 for t, _ in points)
    return 0.0 if var == 0 else sum((t - mt) * (v - mv) for t, v in points) / var * 3600.0


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default=os.path.join(REPO, "build", "release"),
                        help="build dir with bin/doa-slamd (an asan or tsan preset for the long soak)")
    parser.add_argument("--sim-build", default=None, help="build dir with bin/doa-sim (default --build)")
    parser.add_argument("--minutes", type=float, default=2.0, help="simulated driving, minutes")
    parser.add_argument("--work", default=os.path.join(REPO, "build", "soak"))
    parser.add_argument("--speed", type=float, default=1.0,
                        help="replay pace (doa-slamd --speed): times are reported in driving time")
    parser.add_argument("--window-min", type=float, default=5.0,
                        help="latency windows, minutes of driving")
    parser.add_argument("--warmup-min", type=float, default=4.0,
                        help="RSS before this (minutes of driving: the first lap builds the map) "
                             "is left out of the slope")
    parser.add_argument("--max-rss-slope-mb-per-h", type=float, default=8.0)
    parser.add_argument("--max-p99-ratio", type=float, default=2.0)
    parser.add_argument("--set", action="append", default=None,
                        help=f"config override table.key=value (default: {' '.join(DEFAULT_SET)})")
    args = parser.parse_args()
    overrides = DEFAULT_SET if args.set is None else args.set
    sim_build = args.sim_build or args.build
    if os.path.isdir(args.work):
        shutil.rmtree(args.work)
    os.makedirs(args.work)
    scenario = os.path.join(args.work, "soak-office.toml")
    laps = laps_scenario(args.minutes, scenario)
    replay = os.path.join(args.work, "replay")
    log(f"simulating {laps} lap(s) of eval-office ({args.minutes:.0f} min requested)")
    full = os.path.join(args.work, "replay-laps")
    subprocess.run([os.path.join(sim_build, "bin", "doa-sim"), "run", "--scenario", scenario,
                    "--out", full, "--quiet"], check=True)
    # Exactly the minutes asked for (the last lap cut where they end).
    sys.path.insert(0, os.path.join(REPO, "tests", "board"))
    import hil  # noqa: E402
    hil.truncate_replay(full, replay, args.minutes * 60.0)
    shutil.rmtree(full)
    with open(os.path.join(replay, "meta.txt"), encoding="utf-8") as handle:
        meta = dict(l.strip().split("=", 1) for l in handle if "=" in l and not l.startswith("#"))
    drive_s = float(meta["duration_s"])
    config = os.path.join(args.work, "doa-slamd.toml")
    soak_config(config, overrides)
    out = os.path.join(args.work, "out")
    env = dict(os.environ)
    # ASan's quarantine holds freed memory up to 256 MB by default, which would read as a slope.
    env.setdefault("ASAN_OPTIONS", "quarantine_size_mb=16:detect_leaks=1")
    env.setdefault("TSAN_OPTIONS", "halt_on_error=1:report_signal_unsafe=0")
    daemon_log = open(os.path.join(args.work, "doa-slamd.log"), "w", encoding="utf-8")
    cmd = [os.path.join(args.build, "bin", "doa-slamd"), "--replay", replay, "--out", out,
           "--config", config, "--log-level", "warn", "--speed", str(args.speed)]
    log(f"{' '.join(cmd)}  (drive {drive_s / 60:.1f} min, overrides {' '.join(overrides) or 'none'})")
    daemon = subprocess.Popen(cmd, stdout=daemon_log, stderr=subprocess.STDOUT, env=env)
    sock_path = os.path.join(out, "doa-slamd.sock")
    start = time.monotonic()
    while not os.path.exists(sock_path):
        if daemon.poll() is not None or time.monotonic() - start > 120:
            log(f"doa-slamd did not come up (exit {daemon.poll()}); see {daemon_log.name}")
            return 1
        time.sleep(0.1)
    time.sleep(0.2)
    stream = {"lines": 0, "error": ""}

    def follow():
        try:
            c = Client(sock_path)
            c.request("subscribe")
            while True:
                c.line()
                stream["lines"] += 1
        except (OSError, ConnectionError) as error:
            stream["error"] = str(error)

    threading.Thread(target=follow, daemon=True).start()
    poller = Client(sock_path)
    samples = []  # (t_s, rss_mb, status fields)
    updates = []  # (t_s, update_ms) once per filter update
    last_updates = -1
    last = {}
    while daemon.poll() is None:
        try:
            status = fields(poller.request("status"))
        except (OSError, ConnectionError):
            break
        t = (time.monotonic() - start) * args.speed  # driving time
        try:
            rss = rss_mb(daemon.pid)
        except OSError:
            break
        samples.append((t, rss, status))
        n = int(status.get("slam_updates", 0))
        if n != last_updates and last_updates >= 0:
            updates.append((t, float(status.get("update_ms", "nan"))))
        last_updates = n
        last = status
        time.sleep(0.5)
    code = daemon.wait()
    daemon_log.close()
    wall_s = time.monotonic() - start
    drive_done_s = wall_s * args.speed

    windows = []
    w = args.window_min * 60.0
    for k in range(int(math.ceil(drive_done_s / w))):
        inside = [ms for t, ms in updates if k * w <= t < (k + 1) * w]
        rss = [r for t, r, _ in samples if k * w <= t < (k + 1) * w]
        if inside:
            windows.append({"window": k, "from_min": k * args.window_min, "updates": len(inside),
                            "p50_ms": percentile(inside, 0.5), "p99_ms": percentile(inside, 0.99),
                            "max_ms": max(inside), "rss_mb": max(rss) if rss else float("nan"),
                            "complete": (k + 1) * w <= drive_done_s})
    for win in windows:
        log(f"window {win['window']} ({win['from_min']:.0f}-{win['from_min'] + args.window_min:.0f} "
            f"min): {win['updates']} updates, update_ms p50 {win['p50_ms']:.1f} p99 "
            f"{win['p99_ms']:.1f} max {win['max_ms']:.1f}, RSS {win['rss_mb']:.1f} MB")
    warm = [(t, r) for t, r, _ in samples if t >= args.warmup_min * 60.0]
    slope = slope_per_hour(warm) if len(warm) >= 10 else float("nan")  # per hour of driving
    # The second half alone: whether the growth is levelling off (a bound being approached, e.g.
    # particles' copy-on-write tiles) or steady (a leak).
    half = [(t, r) for t, r, _ in samples if t >= drive_done_s / 2]
    slope_second_half = slope_per_hour(half) if len(half) >= 10 else float("nan")
    drops = {k: int(last.get(k, 0)) for k in ("scan_drops", "odometry_drops", "dropped_late",
                                              "dropped_too_old", "stream_lines_dropped",
                                              "clients_closed_slow")}
    full = [x for x in windows if x["complete"]] or windows
    ratio = max(x["p99_ms"] for x in full) / full[0]["p99_ms"] if full and full[0]["p99_ms"] > 0 else float("nan")
    summary = {"exit_code": code, "drive_min": drive_s / 60.0, "wall_min": wall_s / 60.0,
               "laps": laps, "updates": int(last.get("slam_updates", 0)),
               "scans": int(last.get("slam_scans", 0)), "rss_first_mb": samples[0][1] if samples else None,
               "rss_last_mb": samples[-1][1] if samples else None,
               "rss_slope_mb_per_h": slope, "rss_slope_second_half_mb_per_h": slope_second_half, "p99_ratio": ratio, "drops": drops,
               "stream_lines_read": stream["lines"], "build": args.build, "overrides": overrides,
               "windows": windows,
               "rss_samples": [(round(t, 1), round(r, 2)) for t, r, _ in samples]}
    with open(os.path.join(args.work, "soak.json"), "w", encoding="utf-8") as handle:
        json.dump(summary, handle, indent=1)
    failures = []
    if code != 0:
        failures.append(f"doa-slamd exited {code} (see {os.path.join(args.work, 'doa-slamd.log')})")
    if drops["scan_drops"] or drops["odometry_drops"]:
        failures.append(f"queue overflow: {drops}")
    if not math.isnan(slope) and slope > args.max_rss_slope_mb_per_h:
        failures.append(f"RSS slope {slope:.1f} MB/h > {args.max_rss_slope_mb_per_h}")
    if not math.isnan(ratio) and ratio > args.max_p99_ratio:
        failures.append(f"p99 update latency grew {ratio:.2f}x across windows")
    if stream["lines"] == 0:
        failures.append(f"the pose stream delivered nothing ({stream['error']})")
    log(f"summary: exit {code}, {drive_s / 60:.1f} min of driving in {wall_s / 60:.1f} min, "
        f"{summary['updates']} updates, {summary['scans']} scans, RSS {summary['rss_first_mb']:.1f} -> "
        f"{summary['rss_last_mb']:.1f} MB, slope after warm-up {slope:.2f} MB/h (second half "
        f"{slope_second_half:.2f} MB/h), p99 max/first "
        f"window {ratio:.2f}, drops {drops}, {stream['lines']} stream lines read")
    log("result=" + ("PASS" if not failures else "FAIL " + "; ".join(failures)))
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())

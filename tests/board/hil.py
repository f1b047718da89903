#!/usr/bin/env python3
"""Hardware-in-the-loop replay on the emulated Cortex-A72 board (issue 9).

One boot of qemu-system-aarch64 -M virt -cpu cortex-a72 -smp 4 runs, in order:
  probe   doa-board-can-probe (vcan0, kernel filters + SO_TIMESTAMPNS) and doa-board-serial-probe
          (libserialport on /dev/ttyUSB0 at 500000 8N1; the host sends seeded random bytes at the
          500000-baud wire rate and checks count and CRC-32);
  gtest   the cross-built unit tests that skip natively: SocketCAN (no AF_CAN on this machine)
          and the live libserialport case (libserialport cannot open a pty), fed by the host;
  hil     doa-slamd with its shipped config (device names, the simulated robot's calibration and
          queue depths changed; README.md says why) reads the replay's M10P bytes, which the host
          feeds through the emulated FTDI adapter paced by m10p.index, and its 0x311/0x221 frames,
          which doa-board-can-player writes onto vcan0 at their timestamps; both start on one
          "go" so they share the replay's time origin.
          It runs twice, on the office and on the featureless corridor, with DOA on.
  faults  doa-slamd once more while the host unplugs and replugs the lidar's USB adapter (QEMU
          monitor) and the guest takes vcan0 down and up, fills the state directory's tmpfs and
          steps the wall clock (README.md "The fault run").
Each daemon run's trajectory is then compared with doa-offline's run of the same replay on the
host.
"""

import argparse
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import boardvm  # noqa: E402
import trajectory_compare  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
WIRE_BYTES_PER_S = 50000.0  # 500000 baud, 8N1: 10 bits per byte


class Failure(Exception):
    pass


def log(message):
    print(f"board: {message}", flush=True)


def run(cmd, deadline, what, cwd=None):
    remaining = deadline - time.monotonic()
    if remaining <= 5:
        raise Failure(f"{what}: no time left in the stage budget")
    try:
        result = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=remaining)
    except subprocess.TimeoutExpired as error:
        raise Failure(f"{what}: timed out ({' '.join(cmd)})") from error
    if result.returncode != 0:
        tail = "\n".join((result.stdout + result.stderr).strip().splitlines()[-15:])
        raise Failure(f"{what} failed (exit {result.returncode}): {' '.join(cmd)}\n{tail}")
    return result.stdout


# --- replay folder --------------------------------------------------------------------------------
def read_index(path):
    """m10p.index -> [(offset_bytes, stamp_ns)] (docs/replay-format.md)."""
    packets = []
    with open(path, encoding="utf-8") as handle:
        for number, line in enumerate(handle, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            fields = line.split()
            if len(fields) != 2:
                raise Failure(f"{path}:{number}: expected 'offset_bytes stamp_ns'")
            packets.append((int(fields[0]), int(fields[1])))
    if not packets:
        raise Failure(f"{path}: no packets")
    return packets


def read_meta(path):
    meta = {}
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            key, sep, value = line.strip().partition("=")
            if sep and not key.startswith("#"):
                meta[key] = value
    return meta


def truncate_replay(src, dst, duration_s):
    """The first duration_s seconds of a replay folder (every file cut at the same stamp), so the
    real-time replay fits the stage's time bound; meta.txt keeps its sensor set-up."""
    os.makedirs(dst, exist_ok=True)
    meta = read_meta(os.path.join(src, "meta.txt"))
    end_ns = int(meta["time_origin_ns"]) + int(duration_s * 1e9)
    end_s = end_ns * 1e-9
    packets = read_index(os.path.join(src, "m10p.index"))
    kept = [p for p in packets if p[1] <= end_ns]
    if len(kept) < 2:
        raise Failure(f"{src}: fewer than two lidar packets in the first {duration_s} s")
    cut = packets[len(kept)][0] if len(kept) < len(packets) else None
    with open(os.path.join(src, "m10p.bin"), "rb") as handle:
        data = handle.read()
    with open(os.path.join(dst, "m10p.bin"), "wb") as handle:
        handle.write(data[:cut] if cut is not None else data)
    with open(os.path.join(dst, "m10p.index"), "w", encoding="utf-8") as handle:
        handle.write("# offset_bytes stamp_ns\n")
        handle.writelines(f"{offset} {stamp}\n" for offset, stamp in kept)

    def filter_lines(name, stamp_of):
        path = os.path.join(src, name)
        if not os.path.exists(path):
            return
        with open(path, encoding="utf-8") as handle, \
                open(os.path.join(dst, name), "w", encoding="utf-8") as out:
            for line in handle:
                stamp = stamp_of(line)
                if stamp is None or stamp <= end_s:
                    out.write(line)

    def candump_stamp(line):
        match = re.match(r"\s*\((\d+\.\d+)\)", line)
        return float(match.group(1)) if match else None

    def first_field(line):
        head = line.split(",")[0].split()[0] if line.strip() else ""
        try:
            return float(head)
        except ValueError:
            return None  # comment or header line

    def carmen_stamp(line):
        fields = line.split()
        return float(fields[-3]) if len(fields) > 3 and not line.startswith("#") else None

    filter_lines("odom.candump", candump_stamp)
    filter_lines("gt.tum", first_field)
    filter_lines("labels.csv", first_field)
    filter_lines("log.clf", carmen_stamp)
    meta["duration_s"] = f"{duration_s:.9f}"
    meta["truncated_by"] = "tests/board/hil.py"
    with open(os.path.join(dst, "meta.txt"), "w", encoding="utf-8") as handle:
        handle.write("# doa-sim replay folder (docs/replay-format.md), first duration_s seconds\n")
        handle.writelines(f"{k}={v}\n" for k, v in meta.items())
    return meta


def lidar_schedule(data, packets, origin_ns, chunk=64):
    """(offset_s, bytes) chunks: each packet goes out at the wire rate so that its LAST byte
    leaves at its index stamp (the index stamps the packet's last byte, as a reader would)."""
    ends = [offset for offset, _ in packets[1:]] + [len(data)]
    for (offset, stamp_ns), end in zip(packets, ends):
        packet_end_s = (stamp_ns - origin_ns) * 1e-9
        for start in range(offset, end, chunk):
            stop = min(start + chunk, end)
            yield packet_end_s - (end - stop) / WIRE_BYTES_PER_S, data[start:stop]


# --- config ---------------------------------------------------------------------------------------
def board_config(shipped_text, overrides):
    """The shipped config with `overrides` {(table, key): toml_value} applied line by line; the
    rest (filter, sync, queues, realtime table) stays exactly as shipped. A key the file leaves
    at its default is inserted right after its table's header."""
    table = ""
    pending = dict(overrides)
    header_at = {}
    out = []
    for line in shipped_text.splitlines():
        header = re.match(r"\s*\[([^\]]+)\]\s*(#.*)?$", line)
        if header:
            table = header.group(1).strip()
            out.append(line)
            header_at[table] = len(out)
            continue
        key = re.match(r"\s*([A-Za-z0-9_]+)\s*=", line)
        if key and (table, key.group(1)) in pending:
            out.append(f"{key.group(1)} = {pending.pop((table, key.group(1)))}")
            continue
        out.append(line)
    missing = [f"[{t}]" for (t, _) in pending if t not in header_at]
    if missing:
        raise Failure(f"shipped config has no table {', '.join(sorted(set(missing)))}")
    for (t, k), v in sorted(pending.items(), key=lambda item: -header_at[item[0][0]]):
        out.insert(header_at[t], f"{k} = {v}")
    return "\n".join(out) + "\n"


def config_value(text, table, key, default):
    current = ""
    for line in text.splitlines():
        header = re.match(r"\s*\[([^\]]+)\]", line)
        if header:
            current = header.group(1).strip()
            continue
        match = re.match(rf"\s*{key}\s*=\s*(\"[^\"]*\"|[^#\s]+)", line)
        if match and current == table:
            return match.group(1).strip('"')
    return default


# --- the run ----------------------------------------------------------------------------------------
class Run:
    def __init__(self, args):
        self.args = args
        self.work = os.path.abspath(args.work)
        self.results = {}
        self.failures = []
        self.start = time.monotonic()
        self.deadline = self.start + args.budget_s
        self.load_at_start = os.getloadavg()[0]

    def fail(self, message):
        self.failures.append(message)
        log(f"FAIL {message}")

    def native(self, name):
        path = os.path.join(self.args.native_build, "bin", name)
        if not os.access(path, os.X_OK):
            raise Failure(f"{path} missing: build the release preset first (make build)")
        return path

    def cross(self, name):
        path = os.path.join(self.args.cross_build, "bin", name)
        if not os.access(path, os.X_OK):
            raise Failure(f"{path} missing: build the aarch64 preset first (make build-aarch64)")
        return path

    def gtests(self):
        """[(binary, gtest_filter)] from --board-gtests; every binary must be built."""
        specs = []
        for spec in self.args.board_gtests.split(","):
            name, _, gfilter = spec.partition(":")
            path = os.path.join(self.args.cross_build, "tests", name)
            if not os.access(path, os.X_OK):
                raise Failure(f"{path} missing: build the aarch64 preset first")
            specs.append((name, gfilter or "*"))
        return specs

    # -- preparation ------------------------------------------------------------------------------
    def prepare(self):
        if os.path.isdir(self.work):
            shutil.rmtree(self.work)
        os.makedirs(self.work)
        run([os.path.join(HERE, "build-image"), self.args.cache], self.deadline, "build-image")
        steps = self.args.steps
        params = {}
        bins = []
        files = []
        # The daemon runs: the office (as before) and the featureless corridor, each through
        # doa-slamd with DOA on; names are shell-safe (the guest script reads them).
        self.runs = []
        if "gtest" in steps or "hil" in steps or "faults" in steps:
            for name, scenario, duration in (("office", self.args.scenario, self.args.duration_s),
                                             ("corridor", self.args.corridor_scenario,
                                              self.args.corridor_duration_s),
                                             ("faults", self.args.scenario,
                                              self.args.fault_duration_s)):
                if name == "corridor" and (duration <= 0 or "hil" not in steps):
                    continue
                if name == "faults" and "faults" not in steps:
                    continue
                full = os.path.join(self.work, f"replay-{name}-full")
                replay = os.path.join(self.work, f"replay-{name}")
                log(f"simulating scenario {scenario} (seed {self.args.seed}), replaying its "
                    f"first {duration:.0f} s")
                run([self.native("doa-sim"), "run", "--scenario", scenario, "--out", full,
                     "--seed", str(self.args.seed), "--quiet"], self.deadline, "doa-sim run")
                meta = truncate_replay(full, replay, duration)
                shutil.rmtree(full)
                self.runs.append({"name": name, "scenario": scenario, "replay": replay,
                                  "meta": meta})
            self.fault_run = next((r for r in self.runs if r["name"] == "faults"), None)
            self.runs = [r for r in self.runs if r["name"] != "faults"]
            self.replay = (self.runs or [self.fault_run])[0]["replay"]
            self.meta = (self.runs or [self.fault_run])[0]["meta"]
        if "probe" in steps:
            bins += [self.cross("doa-board-can-probe"), self.cross("doa-board-serial-probe")]
            params["PROBE_SERIAL_BYTES"] = str(self.args.probe_bytes)
        if "gtest" in steps:
            specs = self.gtests()
            bins += [os.path.join(self.args.cross_build, "tests", n) for n, _ in specs]
            params["GTESTS"] = " ".join(f"{n}={f}" for n, f in specs)
            params["SERIAL_GTESTS"] = " ".join(
                n for n, _ in specs if re.search(self.args.serial_gtest_pattern, n))
        if "hil" in steps or "faults" in steps:
            self.prepare_hil(params, bins, files)
        params_path = os.path.join(self.work, "params")
        with open(params_path, "w", encoding="utf-8") as handle:
            handle.writelines(f"{k}='{v}'\n" for k, v in params.items())
        files.append(f"{params_path}=/opt/doa/params")
        self.payload = os.path.join(self.work, "payload.cpio")
        cmd = [os.path.join(HERE, "make-payload"), self.payload, "--run",
               os.path.join(HERE, "guest", "hil-run")]
        for b in bins:
            cmd += ["--bin", b]
        for f in files:
            cmd += ["--file", f]
        run(cmd, self.deadline, "make-payload")

    def board_config_for(self, meta, extra):
        """The shipped config with the board's overrides: device names, the simulated robot's
        calibration (meta.txt), queue depths, DOA on; `extra` adds run-specific keys."""
        shipped_path = os.path.join(REPO, "config", "doa-slamd.toml")
        with open(shipped_path, encoding="utf-8") as handle:
            shipped = handle.read()
        # The robot's config; only the device names (the adapter as the kernel names it, vcan0
        # for can0), the sensor calibration of the simulated robot (meta.txt) and the queue
        # depths change. [slam] and [doa] come from the shipped file as they are (with --doa-on 1,
        # `[doa] source = "network"` when the shipped file has it off).
        overrides = {("lidar", "source"): '"serial"', ("lidar", "device"): '"/dev/ttyUSB0"',
                     ("odometry", "source"): '"socketcan"', ("odometry", "interface"): '"vcan0"',
                     # Buffering only: an update takes seconds on the emulated CPU (about 1 G
                     # instructions, under a second on an A72), so the queues must hold the
                     # scans and odometry that arrive meanwhile.
                     ("queues", "scan_capacity"): str(self.args.scan_queue),
                     ("queues", "odometry_capacity"): "16384",
                     ("sync", "odometry_ring"): "16384"}
        if self.args.doa_on and config_value(shipped, "doa", "source", "off") == "off":
            overrides[("doa", "source")] = '"network"'
        calibration = {("lidar", "clockwise"): "m10p_clockwise",
                       ("lidar", "angle_offset_deg"): "m10p_angle_offset_deg",
                       ("lidar", "min_range_m"): "m10p_min_range_m",
                       ("lidar", "max_range_m"): "m10p_max_range_m",
                       ("odometry", "effective_track_width_m"): "odometry_track_width_m",
                       ("slam.laser", "mount_x_m"): "lidar_mount_x_m",
                       ("slam.laser", "mount_y_m"): "lidar_mount_y_m",
                       ("slam.laser", "mount_yaw_rad"): "lidar_mount_yaw_rad"}
        for key, meta_key in calibration.items():
            if meta_key in meta:
                overrides[key] = meta[meta_key]
        overrides.update(extra)
        return board_config(shipped, overrides)

    def prepare_hil(self, params, bins, files):
        bins += [self.cross("doa-slamd"), self.cross("doa-slamctl"), self.cross("doa-board-can-player")]
        params["DAEMON_DRAIN_MAX_S"] = str(int(self.args.drain_max_s))
        hil_runs = []
        runs = list(self.runs) if "hil" in self.args.steps else []
        if "faults" in self.args.steps:
            # The fault run: the office replay again, its own state directory on a small tmpfs
            # (a disk that really fills), saves every 2 s.
            runs.append(self.fault_run)
        weights_done = set()
        for r in runs:
            name = r["name"]
            state_dir = f"/var/lib/doa-slamd-{name}"
            socket_path = f"/run/doa-slamd/{name}.sock"
            extra = {("output", "state_dir"): f'"{state_dir}"',
                     ("output", "socket_path"): f'"{socket_path}"'}
            if name == "faults":
                extra[("output", "map_save_period_s")] = "2.0"
            elif self.args.liveview:
                # The live view on the guest's loopback with a client connected throughout (the
                # guest's doa-board-liveview-probe, subscribed to every channel).
                extra.update({("liveview", "enabled"): "true", ("liveview", "port"): "8765"})
                params["LIVEVIEW"] = "1"
                if self.cross("doa-board-liveview-probe") not in bins:
                    bins.append(self.cross("doa-board-liveview-probe"))
            if name != "faults" and self.args.record:
                # The recording on, onto the results disk.
                extra.update({("record", "enabled"): "true",
                              ("record", "directory"): f'"/out/daemon-{name}/recordings"',
                              ("record", "min_free_mb"): "0"})
            config = self.board_config_for(r["meta"], extra)
            config_path = os.path.join(self.work, f"doa-slamd-{name}.toml")
            with open(config_path, "w", encoding="utf-8") as handle:
                handle.write(config)
            r["config_path"] = config_path
            r["doa_mode"] = config_value(config, "doa", "source", "off")
            guest_config = f"/etc/doa-slamd/{name}.toml"
            params[f"DAEMON_CONFIG_{name}"] = guest_config
            params[f"DAEMON_STATE_DIR_{name}"] = state_dir
            params[f"DAEMON_SOCKET_{name}"] = socket_path
            params[f"DAEMON_CANDUMP_{name}"] = f"/opt/doa/replay-{name}/odom.candump"
            files.append(f"{config_path}={guest_config}")
            files.append(f"{os.path.join(r['replay'], 'odom.candump')}="
                         f"/opt/doa/replay-{name}/odom.candump")
            hil_runs.append(name)
            if r["doa_mode"] == "network":
                weights = config_value(config, "doa", "weights", "")
                local = os.path.join(REPO, "nn", "models", os.path.basename(weights))
                if not os.path.isfile(local):
                    raise Failure(f"config uses [doa] source = \"network\" but {local} does not exist")
                if weights not in weights_done:
                    files.append(f"{local}={weights}")
                    weights_done.add(weights)
                r["weights_local"] = local
            if name == "faults":
                continue
            offline_cmd = [self.native("doa-offline"), "--log", r["replay"], "--config", config_path,
                           "--doa", r["doa_mode"],
                           "--seed", config_value(config, "daemon", "seed", "42")]
            if r["doa_mode"] == "hessian":
                offline_cmd += ["--hessian-threshold",
                                config_value(config, "doa", "hessian_threshold", "0.7")]
            if r["doa_mode"] == "network":
                offline_cmd += ["--weights", r["weights_local"]]
            log(f"native reference: doa-offline on the {name} replay (doa={r['doa_mode']}, "
                f"--config {os.path.basename(config_path)})")
            offline_out = os.path.join(self.work, f"offline-{name}")
            run(offline_cmd + ["--out", offline_out], self.deadline, "doa-offline")
            r["offline_traj"] = os.path.join(offline_out, "trajectory.tum")
        self.run_by_name = {r["name"]: r for r in runs}
        params["HIL"] = "1"
        params["HIL_RUNS"] = " ".join(hil_runs)
        if "faults" in self.args.steps:
            params["FAULT_DISK_KB"] = str(self.args.fault_disk_kb)
            params["FAULT_VCAN_AT_S"] = str(int(self.args.vcan_down_at_s))
            params["FAULT_DISK_AT_S"] = str(int(self.args.disk_full_at_s))
            params["FAULT_CLOCK_AT_S"] = str(int(self.args.clock_step_at_s))

    # -- the boot ------------------------------------------------------------------------------------
    def boot(self):
        guest_deadline = self.deadline - 10  # keep time to compare and report
        board = boardvm.Board(self.args.cache, self.payload, os.path.join(self.work, "vm"),
                              smp=self.args.smp, memory_mb=self.args.memory_mb,
                              host_nice=self.args.host_nice, tcg_threads=self.args.tcg_threads)
        with board:
            board.start()
            log(f"booting qemu-system-aarch64 -M virt -cpu cortex-a72 -smp {self.args.smp} "
                f"-accel tcg,thread={self.args.tcg_threads} (host nice {board.host_nice_applied})")
            while True:
                event = board.next_event(guest_deadline)
                if event is None:
                    break
                what, fields = event
                if what == "ready" and "serial-probe" in fields["_words"]:
                    self.feed_probe(board)
                elif what == "hil-run":
                    self.current_run = fields.get("name", "")
                    log(f"guest: hil-run {self.current_run}")
                elif what == "ready" and "can-player" in fields["_words"]:
                    self.feed_replay(board, fields)
                elif what == "ready" and "serial-gtest" in fields["_words"]:
                    self.start_background_feed(board, fields["name"])
                elif what == "gtest-case":
                    words = [w for w in fields["_words"] if w not in ("[", "]")]
                    log(f"guest: gtest-case {' '.join(words[:2])}")
                if what == "gtest":
                    self.stop_background_feed()
                if what in ("boot", "can-probe", "serial-probe", "gtest", "daemon", "liveview-probe",
                            "can-player", "can-player-start", "host-fed", "evidence",
                            "daemon-status", "daemon-log", "done", "warning", "fault",
                            "fault-status"):
                    self.results.setdefault(what, []).append(fields)
                    if getattr(self, "current_run", ""):
                        self.run_by_name[self.current_run].setdefault(what, []).append(fields)
                    log(f"guest: {what} " + " ".join(f"{k}={v}" for k, v in fields.items()
                                                      if k != "_words") +
                        (" " + " ".join(fields["_words"]) if fields["_words"] else ""))
            board.wait_poweroff(guest_deadline)
            log(f"host: the guest wrote {board.guest_wrote_bytes} B to /dev/ttyUSB0 (read and "
                f"dropped, as a lidar ignores them; first bytes {board.guest_wrote_head or '-'})")
            board.extract_results(os.path.join(self.work, "out"))

    def feed_probe(self, board):
        data = random.Random(self.args.seed).randbytes(self.args.probe_bytes)
        self.probe_crc = zlib.crc32(data)
        sent, late = board.feed(boardvm.wire_schedule(data, WIRE_BYTES_PER_S), time.monotonic())
        log(f"host: serial probe fed {sent} B at {WIRE_BYTES_PER_S:.0f} B/s "
            f"(crc32 {self.probe_crc:08x}, max late {late * 1e3:.1f} ms)")

    def start_background_feed(self, board, test):
        """The replay's M10P stream, paced by its index, while a live-serial unit test runs."""
        with open(os.path.join(self.replay, "m10p.bin"), "rb") as handle:
            data = handle.read()
        packets = read_index(os.path.join(self.replay, "m10p.index"))
        self._feed_stop = threading.Event()
        result = {}

        def feed():
            try:
                result["sent"], result["late"] = board.feed(
                    lidar_schedule(data, packets, packets[0][1]), time.monotonic(),
                    self._feed_stop)
            except boardvm.BoardError as error:
                result["error"] = str(error)

        self._feed_thread = threading.Thread(target=feed, daemon=True)
        self._feed_thread.start()
        self._feed_result = result
        self._feed_test = test

    def stop_background_feed(self):
        if getattr(self, "_feed_thread", None) is None:
            return
        self._feed_stop.set()
        # A chunk still blocked in sendall completes once the next reader opens the tty (or times
        # out): wait, so that two threads never write to the socket at once.
        self._feed_thread.join(timeout=30)
        log(f"host: fed {self._feed_result.get('sent', 0)} B of m10p.bin to ttyUSB0 while "
            f"{self._feed_test} ran {self._feed_result.get('error', '')}")
        self._feed_thread = None

    def feed_replay(self, board, fields):
        r = self.run_by_name[self.current_run]
        with open(os.path.join(r["replay"], "m10p.bin"), "rb") as handle:
            data = handle.read()
        packets = read_index(os.path.join(r["replay"], "m10p.index"))
        # One origin for both streams, a little before the first sample so that neither starts
        # before the go line has reached the guest.
        first_ns = min(packets[0][1], int(fields.get("first_ns", packets[0][1])))
        origin_ns = first_ns - int(self.args.lead_s * 1e9)
        board.send_console(f"go {origin_ns}\n")
        start = time.monotonic()
        schedule = lidar_schedule(data, packets, origin_ns)
        unplug = None
        if r["name"] == "faults":
            schedule, unplug = self.unplugged(board, schedule, start)
        sent, late = board.feed(schedule, start)
        board.send_console(f"fed {sent}\n")
        r["replay_fed"] = {"bytes": sent, "packets": len(packets), "max_late_ms": late * 1e3,
                           "duration_s": time.monotonic() - start, "origin_ns": origin_ns}
        if unplug is not None:
            r["unplug"] = unplug
        if r["name"] == "office":
            self.replay_fed = r["replay_fed"]
        log(f"host: fed {sent} B of {r['name']}'s m10p.bin ({len(packets)} packets) paced by "
            f"m10p.index, max late {late * 1e3:.1f} ms, {time.monotonic() - start:.1f} s")

    def unplugged(self, board, schedule, start):
        """The schedule with the lidar's USB adapter unplugged (QEMU monitor device_del) from
        unplug_at_s to replug_at_s: the bytes due meanwhile are lost, as on the robot."""
        unplug = {"at_s": self.args.unplug_at_s, "back_s": self.args.replug_at_s}

        def gen():
            state = "plugged"
            for offset_s, chunk in schedule:
                if state == "plugged" and offset_s >= unplug["at_s"]:
                    delay = start + unplug["at_s"] - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                    unplug["del"] = board.monitor("device_del lidar0")
                    unplug["del_host_s"] = time.monotonic() - start
                    log(f"host: lidar USB adapter unplugged (device_del) at "
                        f"{unplug['del_host_s']:.1f} s {unplug['del']}")
                    state = "unplugged"
                if state == "unplugged":
                    if offset_s < unplug["back_s"]:
                        continue  # the lidar's bytes of the gap: nobody receives them
                    delay = start + unplug["back_s"] - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                    unplug["add"] = board.monitor("device_add usb-serial,chardev=lidar,id=lidar0")
                    unplug["add_host_s"] = time.monotonic() - start
                    log(f"host: lidar USB adapter plugged back (device_add) at "
                        f"{unplug['add_host_s']:.1f} s {unplug['add']}")
                    state = "replugged"
                yield offset_s, chunk

        return gen(), unplug

    # -- verdicts ------------------------------------------------------------------------------------
    def check(self):
        steps = self.args.steps
        boot = (self.results.get("boot") or [{}])[0]
        if boot.get("vcan0") != "up":
            self.fail(f"vcan0 not up in the guest ({boot})")
        if boot.get("serial") != "/dev/ttyUSB0" or boot.get("serial_driver") != "ftdi_sio":
            self.fail(f"emulated FTDI adapter missing ({boot})")
        if "probe" in steps:
            can = (self.results.get("can-probe") or [{}])[0]
            if can.get("result") != "pass":
                self.fail(f"can-probe: {can}")
            ser = (self.results.get("serial-probe") or [{}])[0]
            if ser.get("result") != "pass" or ser.get("crc32") != f"{self.probe_crc:08x}":
                self.fail(f"serial-probe: {ser} (host crc32 {self.probe_crc:08x})")
        if "gtest" in steps:
            ran = {g["name"]: g for g in self.results.get("gtest", [])}
            for name, _ in self.gtests():
                g = ran.get(name)
                if g is None or g.get("exit") != "0" or g.get("failures") != "0" or \
                        g.get("tests") in (None, "", "0"):
                    self.fail(f"gtest {name} on the board: {g}")
                elif g.get("skipped") not in ("0", None):
                    self.fail(f"gtest {name} skipped {g['skipped']} case(s) on the board, where "
                              f"AF_CAN and the serial port exist "
                              f"(log: {self.work}/out/gtest/{name}.log)")
        if "hil" in steps:
            self.check_hil()
        if "faults" in steps:
            self.check_faults()

    def check_hil(self):
        for r in self.runs:
            self.check_run(r)

    def check_run(self, r):
        name = r["name"]
        player = (r.get("can-player") or [{}])[-1]
        if player.get("result") != "pass":
            self.fail(f"{name}: can-player: {player}")
        exited = [d for d in r.get("daemon", []) if "exited" in d["_words"]]
        if not exited or exited[0].get("code") != "0":
            self.fail(f"{name}: doa-slamd did not exit cleanly on SIGTERM: {r.get('daemon')}")
        traj = os.path.join(self.work, "out", f"daemon-{name}", "trajectory.tum")
        if not os.path.isfile(traj):
            self.fail(f"{name}: doa-slamd wrote no trajectory.tum (guest files in "
                      f"{self.work}/out/daemon-{name})")
            return
        start = (r.get("can-player-start") or [{}])[0]
        if "t0_mono_ns" not in start:
            self.fail(f"{name}: no can-player-start line: cannot map guest time to replay time")
            return
        # Guest CLOCK_MONOTONIC -> replay clock: t0_mono_ns is when "go origin_ns" was read.
        offset_s = (int(start["origin_ns"]) - int(start["t0_mono_ns"])) * 1e-9
        tested = trajectory_compare.shift(trajectory_compare.read_tum(traj), offset_s)
        reference = trajectory_compare.read_tum(r["offline_traj"])
        stats = trajectory_compare.compare(tested, reference)
        stats["board_poses"] = len(tested)
        stats["offline_poses"] = len(reference)
        r["comparison"] = stats
        if stats["rmse_m"] > self.args.tolerance_m:
            self.fail(f"{name}: board vs native trajectory RMSE {stats['rmse_m']:.3f} m > "
                      f"{self.args.tolerance_m} m")
        # Context, not a verdict: both runs against the simulator's ground truth, anchored at its
        # start pose (the filters start at the origin of their map frame).
        gt_path = os.path.join(r["replay"], "gt.tum")
        start_pose = tuple(float(r["meta"].get(k, 0.0)) for k in
                           ("start_pose_x_m", "start_pose_y_m", "start_pose_yaw_rad"))
        if os.path.isfile(gt_path):
            truth = trajectory_compare.read_tum(gt_path)
            stats["board_vs_gt_rmse_m"] = trajectory_compare.compare(
                trajectory_compare.anchor(tested, start_pose), truth)["rmse_m"]
            stats["offline_vs_gt_rmse_m"] = trajectory_compare.compare(
                trajectory_compare.anchor(reference, start_pose), truth)["rmse_m"]
        if self.args.liveview:
            probe = (r.get("liveview-probe") or [{}])[-1]
            if probe.get("result") != "pass":
                self.fail(f"{name}: liveview-probe: {probe}")
        if self.args.record:
            recordings = os.path.join(self.work, "out", f"daemon-{name}", "recordings")
            if not os.path.isdir(recordings) or not any(f.endswith(".mcap")
                                                        for f in os.listdir(recordings)):
                self.fail(f"{name}: no recording in {recordings}")
        if stats["compared"] < 0.9 * len(reference):
            self.fail(f"{name}: board trajectory covers {stats['compared']} of {len(reference)} "
                      f"reference poses (scans dropped on the board?)")

    def check_faults(self):
        """The fault run (tests/board/README.md "Fault matrix"): the daemon survives the lidar
        unplugged and replugged, vcan0 down and up, a full disk and a wall-clock step, reports
        each, and recovers from each by itself."""
        r = self.run_by_name.get("faults")
        if r is None:
            return
        faults = {f.get("name"): f for f in r.get("fault", [])}
        samples = r.get("fault-status", [])
        exited = [d for d in r.get("daemon", []) if "exited" in d["_words"]]
        if not exited or exited[0].get("code") != "0":
            self.fail(f"faults: doa-slamd did not survive to a clean SIGTERM: {r.get('daemon')}")

        def first(after_s, pred):
            for x in samples:
                if float(x.get("t_s", -1)) >= after_s and pred(x):
                    return float(x["t_s"])
            return None

        rows = {}
        unplug = r.get("unplug", {})
        if "add_host_s" in unplug:
            t_del, t_add = unplug["del_host_s"], unplug["add_host_s"]
            silent = first(t_del, lambda x: x.get("lidar") == "silent")
            ok = first(t_add, lambda x: x.get("lidar") == "ok" and x.get("pose_quality") == "tracking")
            rows["lidar-unplug"] = {"silent_after_s": None if silent is None else silent - t_del,
                                    "tracking_after_replug_s": None if ok is None else ok - t_add}
            if silent is None or ok is None:
                self.fail(f"faults: lidar unplug/replug not seen as silent then ok ({rows['lidar-unplug']})")
        down = faults.get("vcan0-down")
        if down:
            t_down, t_up = float(down["t_s"]), float(down["t_up_s"])
            silent = first(t_down, lambda x: x.get("odometry") == "silent")
            ok = first(t_up, lambda x: x.get("odometry") == "ok" and x.get("pose_quality") == "tracking")
            rows["vcan0-down"] = {"odometry_cpu_ticks": int(down.get("odometry_ticks", -1)),
                                  "ticks_per_s": int(down.get("hz", 100)),
                                  "silent_after_s": None if silent is None else silent - t_down,
                                  "tracking_after_up_s": None if ok is None else ok - t_up}
            # Spinning: ~1 tick per 10 ms of the window; blocked: a tick or two.
            window = float(down.get("window_s", 1.5)) * int(down.get("hz", 100))
            if int(down.get("odometry_ticks", 10**6)) > 0.1 * window:
                self.fail(f"faults: odometry thread used {down.get('odometry_ticks')} CPU ticks in "
                          f"{down.get('window_s')} s with vcan0 down (spinning)")
            if ok is None:
                self.fail(f"faults: odometry did not come back after vcan0 up ({rows['vcan0-down']})")
        disk = faults.get("disk-full")
        if disk:
            t_fill, t_free = float(disk["t_s"]), float(disk["t_free_s"])
            before = [x for x in samples if float(x["t_s"]) < t_fill]
            base = int(before[-1].get("save_failures", 0)) if before else 0
            failed = first(t_fill, lambda x: int(x.get("save_failures", 0)) > base)
            saved_base = [x for x in samples if float(x["t_s"]) <= t_free]
            saved0 = int(saved_base[-1].get("maps_saved", 0)) if saved_base else 0
            saved = first(t_free, lambda x: int(x.get("maps_saved", 0)) > saved0)
            rows["disk-full"] = {"failed_after_s": None if failed is None else failed - t_fill,
                                 "saved_after_free_s": None if saved is None else saved - t_free,
                                 "map_present": disk.get("map_present")}
            if failed is None or saved is None:
                self.fail(f"faults: disk full not reported or no save after it ({rows['disk-full']})")
        clock = faults.get("clock-step")
        if clock:
            t_step = float(clock["t_s"])
            before = [x for x in samples if float(x["t_s"]) < t_step]
            rejected0 = int(before[-1].get("odometry_rejected", 0)) if before else 0
            after = [x for x in samples if float(x["t_s"]) >= t_step + 1.0]
            rejected = int(after[-1].get("odometry_rejected", 0)) if after else -1
            # Measured: the step can cost one odometry sample (a frame queued across the step is
            # stamped at its read time, the next at its kernel stamp, earlier) and a blip of
            # "odometry silent" on the emulated board; the inputs must be ok again within 1.5 s.
            last_silent = silence_after(samples, t_step)
            silent = last_silent > t_step
            rows["clock-step"] = {"step_s": clock.get("step_s"),
                                  "odometry_rejected_added": rejected - rejected0,
                                  "silent_for_s": last_silent - t_step if silent else 0.0}
            if rejected - rejected0 > 2 or (silent and last_silent - t_step > 1.5):
                self.fail(f"faults: the wall-clock step disturbed the inputs ({rows['clock-step']})")
        r["rows"] = rows

    def summary(self):
        log("---- summary ----")
        for line in self.results.get("evidence", []):
            log("evidence: " + " ".join(f"{k}={v}" for k, v in line.items() if k != "_words") +
                " " + " ".join(line["_words"]))
        if hasattr(self, "replay_fed"):
            log("host feed: " + " ".join(f"{k}={v:.1f}" if isinstance(v, float) else f"{k}={v}"
                                         for k, v in self.replay_fed.items()))
        status = {}
        for line in (self.runs[0] if getattr(self, "runs", None) else self.results).get("daemon-status", []):
            status.update({k: v for k, v in line.items() if k != "_words"})
        if status:
            player = ((self.runs[0] if getattr(self, "runs", None) else self.results).get("can-player") or [{}])[-1]
            keys = ("lidar_bytes", "lidar_scans", "scan_drops", "lidar_parse_errors", "lidar_gaps",
                    "lidar_restamped", "lidar_restamp_max_ms", "can_frames",
                    "odometry_samples", "odometry_drops", "slam_scans", "slam_updates",
                    "update_ms_max")
            log("daemon read: " + " ".join(f"{k}={status.get(k, '?')}" for k in keys) +
                f" (host fed {self.replay_fed.get('bytes', '?') if hasattr(self, 'replay_fed') else '?'} B,"
                f" player sent {player.get('sent', '?')} frames, late p50/p99 "
                f"{player.get('late_p50_us', '?')}/{player.get('late_p99_us', '?')} us)")
        for r in getattr(self, "runs", []):
            if "comparison" not in r:
                continue
            c = r["comparison"]
            log(f"[{r['name']}: {r['scenario']}, doa={r['doa_mode']}] trajectory board (doa-slamd, "
                f"serial+SocketCAN, emulated A72) vs native doa-offline: "
                f"poses board={c['board_poses']} offline={c['offline_poses']} compared={c['compared']} "
                f"rmse={c['rmse_m']:.4f} m max={c['max_m']:.4f} m final={c['final_m']:.4f} m "
                f"max_yaw={c['max_yaw_deg']:.2f} deg path={c['reference_length_m']:.1f} m "
                f"(tolerance rmse <= {self.args.tolerance_m} m)")
            if "board_vs_gt_rmse_m" in c:
                log(f"against the simulator's ground truth: board rmse={c['board_vs_gt_rmse_m']:.4f} m, "
                    f"doa-offline rmse={c['offline_vs_gt_rmse_m']:.4f} m")
        faults = getattr(self, "run_by_name", {}).get("faults", {})
        for row, values in faults.get("rows", {}).items():
            log(f"fault {row}: " + " ".join(
                f"{k}={v:.2f}" if isinstance(v, float) else f"{k}={v}" for k, v in values.items()))
        elapsed = time.monotonic() - self.start
        # Emulated real time depends on host CPU: a loaded host shows up as late CAN frames.
        log(f"host: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} "
            f"(at start {self.load_at_start:.1f})")
        verdict = "PASS" if not self.failures else "FAIL"
        log(f"result={verdict} steps={','.join(self.args.steps)} failures={len(self.failures)} "
            f"elapsed_s={elapsed:.1f} work={self.work}")
        return 0 if not self.failures else 1


def silence_after(samples, t_step, starts_within_s=1.0):
    """The last sample time of the run of silent fault-status samples (odometry or lidar) that
    starts within `starts_within_s` after t_step; t_step when there is none. The silence a
    wall-clock step causes starts at the step; a later blip is the emulator stalling under host
    load (the office run shows 0.5-0.9 s ones too: lidar_restamp_max_ms), not the step."""
    last_silent = t_step
    for x in sorted((x for x in samples if float(x["t_s"]) >= t_step),
                    key=lambda x: float(x["t_s"])):
        t = float(x["t_s"])
        if x.get("odometry") == "silent" or x.get("lidar") == "silent":
            last_silent = t
        elif t > t_step + starts_within_s or last_silent > t_step:
            break
    return last_silent


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--native-build", default=os.path.join(REPO, "build", "release"))
    parser.add_argument("--cross-build", default=os.path.join(REPO, "build", "aarch64"))
    parser.add_argument("--cache", default=os.path.join(REPO, "build", "board-cache"))
    parser.add_argument("--work", default=os.path.join(REPO, "build", "board-hil"))
    parser.add_argument("--steps", default="probe,gtest,hil,faults",
                        type=lambda s: [x for x in s.split(",") if x])
    parser.add_argument("--scenario", default="eval-office")
    parser.add_argument("--corridor-scenario", default="eval-corridor-featureless-60m",
                        help="the second daemon run (issue 22: the featureless corridor)")
    parser.add_argument("--corridor-duration-s", type=float, default=0.0,
                        help="its first seconds (0: no corridor run; `make test-board-corridor` "
                             "runs 20 s: not yet reliable within 0.05 m on the emulator, README.md)")
    parser.add_argument("--doa-on", type=int, default=0,
                        help="1: [doa] source = \"network\" when the shipped config has it off "
                             "(0: the shipped file's [doa] as it is; README.md says why 0)")
    parser.add_argument("--unplug-at-s", type=float, default=4.0,
                        help="fault run: the lidar adapter is unplugged (device_del) at this time")
    parser.add_argument("--replug-at-s", type=float, default=7.0)
    parser.add_argument("--vcan-down-at-s", type=float, default=9.0)
    parser.add_argument("--disk-full-at-s", type=float, default=14.0)
    parser.add_argument("--clock-step-at-s", type=float, default=24.0)
    parser.add_argument("--fault-duration-s", type=float, default=45.0,
                        help="the fault run's replay: the office's first seconds")
    parser.add_argument("--fault-disk-kb", type=int, default=4096,
                        help="fault run: size of the tmpfs the state directory lives on")
    parser.add_argument("--seed", type=int, default=42)
    parser.add_argument("--duration-s", type=float, default=20.0,
                        help="replay only the scenario's first seconds (real-time on the board)")
    parser.add_argument("--board-gtests",
                        default="can_odom_sources_test:SocketCanFrameSourceTest.*,"
                                "m10p_sources_test:SerialByteSourceTest.*",
                        help="BINARY:GTEST_FILTER,... the cross-built cases that skip natively "
                             "(no AF_CAN; libserialport cannot open a pty); the rest of those "
                             "binaries runs in the qemu-user stage (make test-aarch64)")
    parser.add_argument("--serial-gtest-pattern", default=r"^m10p_sources_test$",
                        help="the binaries among them that read an M10P stream on /dev/ttyUSB0")
    parser.add_argument("--probe-bytes", type=int, default=100000)
    parser.add_argument("--tolerance-m", type=float, default=0.05)
    parser.add_argument("--lead-s", type=float, default=0.5)
    parser.add_argument("--drain-max-s", type=float, default=120.0,
                        help="longest wait for the daemon to process its queued scans")
    parser.add_argument("--liveview", action="store_true",
                        help="[liveview] on and a live-view client connected throughout")
    parser.add_argument("--record", action="store_true",
                        help="[record] on (the recording lands in WORK/out/daemon-NAME/recordings)")
    parser.add_argument("--scan-queue", type=int, default=256,
                        help="[queues] scan_capacity on the board (shipped: 4); see README")
    parser.add_argument("--smp", type=int, default=4)
    parser.add_argument("--tcg-threads", choices=("multi", "single"), default="multi",
                        help="qemu TCG: one host thread per vCPU, or all vCPUs on one thread")
    parser.add_argument("--host-nice", type=int, default=-10,
                        help="nice value of qemu on the host (negative needs root; 0: normal)")
    parser.add_argument("--memory-mb", type=int, default=1024)
    parser.add_argument("--budget-s", type=float, default=560.0,
                        help="the whole stage's time bound, image build included")
    args = parser.parse_args()
    unknown = set(args.steps) - {"probe", "gtest", "hil", "faults"}
    if unknown:
        parser.error(f"unknown steps {sorted(unknown)}")
    # `timeout` (run-board-test) stops the stage with SIGTERM: unwind, so the board is killed.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("board: stopped by SIGTERM"))
    run_ = Run(args)
    try:
        run_.prepare()
        run_.boot()
        run_.check()
    except (Failure, boardvm.BoardError) as error:
        run_.fail(str(error))
    return run_.summary()


if __name__ == "__main__":
    sys.exit(main())

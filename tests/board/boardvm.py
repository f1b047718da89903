"""The emulated Cortex-A72 board: boots qemu-system-aarch64 (-M virt -cpu cortex-a72) on the
cached kernel + base initramfs with a per-run payload appended, and talks to it.

Channels (host side):
  console  the guest's ttyAMA0 on qemu's stdio; guest lines for the host start with "DOA-BOARD ".
           Host -> guest control words ("go ...") are written to it; the guest reads them on stdin.
  serial   the emulated FTDI adapter (-device qemu-xhci -device usb-serial): qemu connects to a
           Unix socket the host listens on; bytes written there appear on the guest's /dev/ttyUSB0.
           QEMU attaches the USB device only once the socket is connected, like plugging it in.
  results  a raw virtio-blk disk; the guest init writes /out to it as a tar before powering off.
"""

import ctypes
import os
import queue
import shlex
import signal
import socket
import subprocess
import tarfile
import threading
import time

MARK = "DOA-BOARD "


class BoardError(RuntimeError):
    pass


def read_image_env(cache_dir):
    env = {}
    with open(os.path.join(cache_dir, "image.env"), encoding="utf-8") as handle:
        for line in handle:
            key, _, value = line.strip().partition("=")
            if key:
                env[key] = value
    return env


def parse_fields(line):
    """'DOA-BOARD what w k=v k2="a b"' -> ('what', {'k': 'v', 'k2': 'a b', '_words': ['w']})."""
    body = line[len(MARK):] if line.startswith(MARK) else line
    what, _, rest = body.partition(" ")
    fields = {"_words": []}
    try:
        tokens = shlex.split(rest)
    except ValueError:  # an unbalanced quote in a message: keep the words, lose nothing fatal
        tokens = rest.split()
    for token in tokens:
        key, sep, value = token.partition("=")
        if sep:
            fields[key] = value
        else:
            fields["_words"].append(token)
    return what, fields


class Board:
    def __init__(self, cache_dir, payload, workdir, smp=4, memory_mb=1024, icount_shift=None,
                 with_serial=True, results_disk_mb=64, console_log="console.log", host_nice=0,
                 tcg_threads="multi"):
        self.image = read_image_env(cache_dir)
        self.payload = payload
        self.workdir = workdir
        self.smp = smp
        self.memory_mb = memory_mb
        self.icount_shift = icount_shift
        self.with_serial = with_serial
        self.results_disk_mb = results_disk_mb
        self.host_nice = host_nice
        self.tcg_threads = tcg_threads
        self.host_nice_applied = 0
        self.console_log_path = os.path.join(workdir, console_log)
        # The QEMU monitor (HMP) on a Unix socket: device_del / device_add unplug and replug the
        # emulated USB lidar adapter (tests/board/README.md "Fault matrix").
        self.monitor_path = os.path.join(workdir, "monitor.sock")
        self.proc = None
        self.serial = None
        self.guest_wrote_bytes = 0  # bytes the guest wrote to /dev/ttyUSB0 (read and dropped)
        self.guest_wrote_head = ""
        self.board_lines = []
        self._lines = queue.Queue()
        self._listener = None
        self._reader = None
        self.boot_started = 0.0

    # --- lifecycle ------------------------------------------------------------------------------
    def start(self, connect_timeout_s=20.0):
        os.makedirs(self.workdir, exist_ok=True)
        initrd = os.path.join(self.workdir, "initrd.cpio")
        with open(initrd, "wb") as out:
            for part in (self.image["BASE_INITRAMFS"], self.payload):
                with open(part, "rb") as src:
                    out.write(src.read())
        results = os.path.join(self.workdir, "results.img")
        with open(results, "wb") as disk:
            disk.truncate(self.results_disk_mb * 1024 * 1024)

        cmd = ["qemu-system-aarch64", "-M", "virt", "-cpu", "cortex-a72", "-smp", str(self.smp),
               "-accel", f"tcg,thread={'single' if self.icount_shift is not None else self.tcg_threads}",
               "-m", str(self.memory_mb), "-nic", "none", "-display", "none",
               "-monitor", f"unix:{self.monitor_path},server=on,wait=off",
               "-serial", "stdio", "-no-reboot", "-kernel", self.image["KERNEL"], "-initrd", initrd,
               "-append", "console=ttyAMA0 rdinit=/init quiet loglevel=1 panic=-1",
               "-drive", f"file={results},if=none,format=raw,id=results",
               "-device", "virtio-blk-pci,drive=results"]
        if self.icount_shift is not None:
            # Guest clock = executed instructions << shift (shift=0: 1 ns per instruction).
            cmd += ["-icount", f"shift={self.icount_shift}"]
        if self.with_serial:
            sock_path = os.path.join(self.workdir, "lidar.sock")
            if os.path.exists(sock_path):
                os.unlink(sock_path)
            self._listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self._listener.bind(sock_path)
            self._listener.listen(1)
            cmd += ["-device", "qemu-xhci", "-chardev", f"socket,id=lidar,path={sock_path}",
                    "-device", "usb-serial,chardev=lidar,id=lidar0"]
        self.boot_started = time.monotonic()
        # The board is a real-time system: with MTTCG, cross-vCPU work (broadcast TLB flushes)
        # waits until every vCPU thread has run, so on a busy host one starved vCPU thread stalls
        # the others (the CAN player's frames go out late). Every qemu thread inherits the nice value set
        # before exec; a negative one needs root, without it the board runs at normal priority.
        nice = self.host_nice

        def lower_nice():
            # qemu must not outlive the harness (a `timeout` kill, a crash): PR_SET_PDEATHSIG.
            try:
                ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)
            except (OSError, AttributeError):
                pass
            if nice:
                try:
                    os.nice(nice)
                except OSError:
                    pass

        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, preexec_fn=lower_nice)
        try:
            with open(f"/proc/{self.proc.pid}/stat", encoding="ascii") as stat:
                self.host_nice_applied = int(stat.read().rsplit(")", 1)[1].split()[16])
        except (OSError, ValueError, IndexError):
            self.host_nice_applied = 0
        self._reader = threading.Thread(target=self._read_console, daemon=True)
        self._reader.start()
        if self.with_serial:
            self._listener.settimeout(connect_timeout_s)
            try:
                self.serial, _ = self._listener.accept()
            except socket.timeout as error:
                self.kill()
                raise BoardError("qemu did not connect the usb-serial chardev socket") from error
            self.serial.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 16)
            # A guest that stops reading the tty back-pressures the socket: fail, never hang.
            self.serial.settimeout(20.0)
            # What the guest writes to the adapter (tty echo while a port is being opened, the
            # tests' writes) must be read: QEMU writes it to this socket while holding its big
            # lock, so a socket that fills freezes the whole emulator (and with it the feed).
            self._drain = threading.Thread(target=self._drain_serial, daemon=True)
            self._drain.start()
        return self

    def _drain_serial(self):
        sock = self.serial
        while sock is not None:
            try:
                data = sock.recv(65536)
            except socket.timeout:
                continue
            except OSError:
                return
            if not data:
                return
            if not self.guest_wrote_head:
                self.guest_wrote_head = data[:16].hex()
            self.guest_wrote_bytes += len(data)

    def _read_console(self):
        with open(self.console_log_path, "w", encoding="utf-8", errors="replace") as log:
            for raw in self.proc.stdout:
                line = raw.decode("utf-8", errors="replace").rstrip("\r\n")
                log.write(line + "\n")
                log.flush()
                start = line.find(MARK)
                if start >= 0:
                    line = line[start:]
                    self.board_lines.append(line)
                    self._lines.put(line)
        self._lines.put(None)

    def kill(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        for sock in (self.serial, self._listener):
            if sock is not None:
                sock.close()
        self.serial = self._listener = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.kill()
        return False

    # --- console --------------------------------------------------------------------------------
    def next_event(self, deadline):
        """The next guest line as (what, fields); None once the board has powered off."""
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise BoardError(f"timed out waiting for the board (console: {self.console_log_path})")
            try:
                line = self._lines.get(timeout=remaining)
            except queue.Empty:
                continue
            if line is None:
                self._lines.put(None)  # later calls see the power-off too
                return None
            return parse_fields(line)

    def expect(self, what, deadline):
        """Waits for the guest line 'DOA-BOARD <what> ...'; returns its fields."""
        while True:
            event = self.next_event(deadline)
            if event is None:
                raise BoardError(f"board powered off before '{MARK}{what}' "
                                 f"(console: {self.console_log_path})")
            if event[0] == what:
                return event[1]

    def send_console(self, text):
        self.proc.stdin.write(text.encode())
        self.proc.stdin.flush()

    def wait_poweroff(self, deadline):
        remaining = max(0.0, deadline - time.monotonic())
        try:
            self.proc.wait(timeout=remaining)
        except subprocess.TimeoutExpired as error:
            self.kill()
            raise BoardError(f"board still running at the deadline; killed "
                             f"(console: {self.console_log_path})") from error
        self._reader.join(timeout=5)
        if self.serial is not None:
            self.serial.close()
            self.serial = None
        return self.proc.returncode

    def lines_named(self, what):
        return [parse_fields(line)[1] for line in self.board_lines
                if parse_fields(line)[0] == what]

    def extract_results(self, dest):
        os.makedirs(dest, exist_ok=True)
        with tarfile.open(os.path.join(self.workdir, "results.img"), "r:") as tar:
            tar.extractall(dest, filter="data") if hasattr(tarfile, "data_filter") \
                else tar.extractall(dest)
        return dest

    def monitor(self, command, timeout_s=10.0):
        """One HMP command on the QEMU monitor; returns its output (the text before the prompt)."""
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as mon:
            mon.settimeout(timeout_s)
            mon.connect(self.monitor_path)
            out = b""
            while not out.rstrip().endswith(b"(qemu)"):  # the banner and first prompt
                out += mon.recv(4096)
            mon.sendall(command.encode() + b"\n")
            out = b""
            while not out.rstrip().endswith(b"(qemu)"):
                chunk = mon.recv(4096)
                if not chunk:
                    break
                out += chunk
        text = out.decode(errors="replace").replace("\r", "")
        return "\n".join(l for l in text.splitlines()[1:] if not l.startswith("(qemu)")).strip()

    def liveness(self, window_s=3.0):
        """Whether QEMU's monitor answers and the guest still writes its console: what tells a
        stuck guest task, a frozen guest and a frozen emulator apart when a feed stalls."""
        lines_before = len(self.board_lines)
        try:
            status = self.monitor("info status", timeout_s=window_s) or "no answer"
        except (socket.timeout, OSError) as error:
            status = f"no answer ({error})"
        time.sleep(window_s)
        return (f"qemu monitor: {status!r}; guest console lines in the last {window_s:.0f} s: "
                f"{len(self.board_lines) - lines_before}; the guest wrote "
                f"{self.guest_wrote_bytes} B to the adapter")

    # --- serial feed ----------------------------------------------------------------------------
    def feed(self, schedule, start_monotonic, stop=None):
        """Writes (time_offset_s, bytes) chunks at start + offset until the schedule ends or the
        `stop` event is set; returns (bytes, max_late_s)."""
        sent = 0
        max_late_s = 0.0
        for offset_s, chunk in schedule:
            if stop is not None and stop.is_set():
                break
            due = start_monotonic + offset_s
            now = time.monotonic()
            if due > now:
                time.sleep(due - now)
            else:
                max_late_s = max(max_late_s, now - due)
            try:
                self.serial.sendall(chunk)
            except (socket.timeout, OSError) as error:
                raise BoardError(f"the guest stopped reading /dev/ttyUSB0 after {sent} bytes "
                                 f"({error}); {self.liveness()}") from error
            sent += len(chunk)
        return sent, max_late_s


def wire_schedule(data, bytes_per_s=50000.0, chunk=64):
    """Chunks of `data` at the pace of a 500000-baud 8N1 wire (10 bits a byte)."""
    for start in range(0, len(data), chunk):
        piece = data[start:start + chunk]
        yield (start + len(piece)) / bytes_per_s, piece

#!/usr/bin/env python3
"""Instruction budgets on the emulated Cortex-A72 (issue 9): boots qemu-system-aarch64 -M virt
-cpu cortex-a72 -smp 1 -icount shift=0, where the guest clock advances 1 ns per executed
instruction, and runs doa-board-budgets (bench/board) on a simulated replay. Prints the table
and writes it to WORK/budgets.md.

One vCPU on purpose: with icount the vCPUs run round-robin on one host thread and the guest clock
is global, so instructions other vCPUs execute would land in the measured intervals.
"""

import argparse
import os
import shutil
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import boardvm  # noqa: E402
from hil import Failure, REPO, HERE, run, log, truncate_replay  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--native-build", default=os.path.join(REPO, "build", "release"))
    parser.add_argument("--cross-build", default=os.path.join(REPO, "build", "aarch64"))
    parser.add_argument("--cache", default=os.path.join(REPO, "build", "board-cache"))
    parser.add_argument("--work", default=os.path.join(REPO, "build", "board-budgets"))
    parser.add_argument("--scenario", default="eval-office")
    parser.add_argument("--seed", type=int, default=42)
    parser.add_argument("--weights", default="",
                        help=".doaw for the inference rows (default: nn/models/doa-agent.doaw if "
                             "shipped, else seeded random weights of the same architecture)")
    parser.add_argument("--duration-s", type=float, default=30.0,
                        help="use the scenario's first seconds")
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--updates", type=int, default=20)
    parser.add_argument("--timeout-s", type=float, default=1800.0)
    parser.add_argument("--config", default=os.path.join(REPO, "config", "doa-slamd.toml"),
                        help="the daemon config whose [slam] tables are priced (default: the "
                             "shipped one)")
    parser.add_argument("--beams", choices=("config", "every"), default="config",
                        help="every: price GMapping's every-beam update instead of the config's "
                             "beam selection")
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("board: stopped by SIGTERM"))
    start = time.monotonic()
    deadline = start + args.timeout_s
    work = os.path.abspath(args.work)
    try:
        if os.path.isdir(work):
            shutil.rmtree(work)
        os.makedirs(work)
        run([os.path.join(HERE, "build-image"), args.cache], deadline, "build-image")
        full = os.path.join(work, "replay-full")
        replay = os.path.join(work, "replay")
        sim = os.path.join(args.native_build, "bin", "doa-sim")
        run([sim, "run", "--scenario", args.scenario, "--out", full, "--seed", str(args.seed),
             "--quiet"], deadline, "doa-sim run")
        truncate_replay(full, replay, args.duration_s)
        shutil.rmtree(full)
        budgets_bin = os.path.join(args.cross_build, "bin", "doa-board-budgets")
        weights = args.weights or os.path.join(REPO, "nn", "models", "doa-agent.doaw")
        # The robot's [slam] settings (the operating point: updates every 0.05 m, so a 30 s
        # replay gives enough of them).
        budget_args = (f"--calls {args.calls} --updates {args.updates} "
                       f"--config /opt/doa/doa-slamd.toml")
        if args.beams != "config":
            budget_args += f" --beams {args.beams}"
        files = [f"{os.path.join(replay, name)}=/opt/doa/replay/{name}"
                 for name in ("m10p.bin", "m10p.index", "odom.candump", "meta.txt")
                 if os.path.exists(os.path.join(replay, name))]
        files.append(f"{os.path.abspath(args.config)}=/opt/doa/doa-slamd.toml")
        if os.path.isfile(weights):
            files.append(f"{weights}=/opt/doa/doa.doaw")
            budget_args += " --weights /opt/doa/doa.doaw"
        params = os.path.join(work, "params")
        with open(params, "w", encoding="utf-8") as handle:
            handle.write(f"BUDGET_ARGS='{budget_args}'\n")
        files.append(f"{params}=/opt/doa/params")
        payload = os.path.join(work, "payload.cpio")
        cmd = [os.path.join(HERE, "make-payload"), payload, "--run",
               os.path.join(HERE, "guest", "budgets-run"), "--bin", budgets_bin]
        for f in files:
            cmd += ["--file", f]
        run(cmd, deadline, "make-payload")

        log("booting qemu-system-aarch64 -M virt -cpu cortex-a72 -smp 1 -icount shift=0")
        board = boardvm.Board(args.cache, payload, os.path.join(work, "vm"), smp=1,
                              icount_shift=0, with_serial=False)
        with board:
            board.start()
            board.wait_poweroff(deadline)
            board.extract_results(os.path.join(work, "out"))
        table_path = os.path.join(work, "out", "budgets.txt")
        if not os.path.isfile(table_path):
            raise Failure(f"no budgets.txt from the guest (console: {board.console_log_path})")
        with open(table_path, encoding="utf-8") as handle:
            text = handle.read()
        table = [line for line in text.splitlines() if not line.startswith("DOA-BOARD ")]
        print("\n".join(table))
        with open(os.path.join(work, "budgets.md"), "w", encoding="utf-8") as handle:
            handle.write("\n".join(table) + "\n")
        for line in text.splitlines():
            if line.startswith("DOA-BOARD icount-check") or line.startswith("DOA-BOARD budgets "):
                log(line[len("DOA-BOARD "):])
        verdict = [boardvm.parse_fields(l)[1] for l in text.splitlines()
                   if l.startswith("DOA-BOARD budgets ")]
        exit_lines = board.lines_named("budgets-exit")
        if not verdict or verdict[-1].get("result") not in ("pass", "over") or \
                not exit_lines or exit_lines[-1].get("code") != "0":
            raise Failure(f"doa-board-budgets failed in the guest: {verdict or text[-500:]}")
        log(f"table written to {os.path.join(work, 'budgets.md')} "
            f"({time.monotonic() - start:.0f} s)")
        return 0
    except (Failure, boardvm.BoardError) as error:
        log(f"FAIL {error}")
        return 1


if __name__ == "__main__":
    sys.exit(main())

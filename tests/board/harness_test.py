#!/usr/bin/env python3
"""Unit tests of the board harness's pure parts (no qemu): the guest-line parser, the lidar
pacing schedule, the config rewrite and the trajectory comparison. CTest runs this natively
(tests/board/CMakeLists.txt)."""

import math
import os
import random
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import boardvm  # noqa: E402
import hil  # noqa: E402
import trajectory_compare  # noqa: E402


class ParseFieldsTest(unittest.TestCase):
    def test_words_keys_and_quoted_values(self):
        what, fields = boardvm.parse_fields(
            'DOA-BOARD serial-probe result=pass description="QEMU USB SERIAL - 1-0" bytes=10')
        self.assertEqual(what, "serial-probe")
        self.assertEqual(fields["result"], "pass")
        self.assertEqual(fields["description"], "QEMU USB SERIAL - 1-0")
        self.assertEqual(fields["bytes"], "10")
        what, fields = boardvm.parse_fields("DOA-BOARD ready can-player frames=3")
        self.assertEqual((what, fields["_words"], fields["frames"]), ("ready", ["can-player"], "3"))

    def test_unbalanced_quote_does_not_raise(self):
        what, fields = boardvm.parse_fields('DOA-BOARD daemon-log error="half open')
        self.assertEqual(what, "daemon-log")
        self.assertEqual(fields["error"], '"half')
        self.assertEqual(fields["_words"], ["open"])


class ScheduleTest(unittest.TestCase):
    def test_each_packet_ends_at_its_index_stamp_at_wire_rate(self):
        data = bytes(range(256)) * 2
        packets = [(0, 1_000_000_000), (160, 1_010_000_000), (330, 1_020_000_000)]
        chunks = list(hil.lidar_schedule(data, packets, origin_ns=900_000_000, chunk=64))
        self.assertEqual(b"".join(c for _, c in chunks), data)
        times = [t for t, _ in chunks]
        self.assertEqual(times, sorted(times))
        # The last chunk of packet 0 (bytes 128..160) leaves at its stamp - origin = 0.1 s.
        ends = {}
        sent = 0
        for t, piece in chunks:
            sent += len(piece)
            ends[sent] = t
        self.assertAlmostEqual(ends[160], 0.1, places=9)
        self.assertAlmostEqual(ends[330], 0.11, places=9)
        self.assertAlmostEqual(ends[len(data)], 0.12, places=9)
        # Within a packet, 64 bytes take 64 / 50000 s on a 500000-baud 8N1 wire.
        self.assertAlmostEqual(ends[160] - ends[128], 32 / hil.WIRE_BYTES_PER_S, places=9)

    def test_wire_schedule_paces_at_the_given_rate(self):
        data = random.Random(42).randbytes(1000)
        chunks = list(boardvm.wire_schedule(data, bytes_per_s=1000.0, chunk=100))
        self.assertEqual(len(chunks), 10)
        self.assertAlmostEqual(chunks[-1][0], 1.0)


class ClockStepSilenceTest(unittest.TestCase):
    @staticmethod
    def samples(states):
        return [{"t_s": f"{t:.2f}", "lidar": lidar, "odometry": "ok"} for t, lidar in states]

    def test_a_silence_starting_at_the_step_lasts_until_the_inputs_are_back(self):
        s = self.samples([(9.5, "ok"), (10.2, "silent"), (10.9, "silent"), (11.6, "silent"),
                          (12.3, "ok"), (13.0, "silent")])
        self.assertAlmostEqual(hil.silence_after(s, 10.0), 11.6)

    def test_a_blip_seconds_after_the_step_is_not_the_step(self):
        s = self.samples([(10.3, "ok"), (11.0, "ok"), (11.7, "ok"), (13.1, "silent"),
                          (13.8, "silent")])
        self.assertEqual(hil.silence_after(s, 10.0), 10.0)

    def test_no_samples_after_the_step_is_no_silence(self):
        self.assertEqual(hil.silence_after(self.samples([(9.0, "silent")]), 10.0), 10.0)


class TruncateReplayTest(unittest.TestCase):
    def test_every_file_is_cut_at_the_same_stamp(self):
        origin = 1_700_000_000_000_000_000
        with tempfile.TemporaryDirectory() as src, tempfile.TemporaryDirectory() as dst:
            def write(name, text):
                with open(os.path.join(src, name), "w", encoding="utf-8") as handle:
                    handle.write(text)
            write("meta.txt", f"# header\ntime_origin_ns={origin}\nscans=3\n")
            with open(os.path.join(src, "m10p.bin"), "wb") as handle:
                handle.write(bytes(30))
            write("m10p.index", f"# offset_bytes stamp_ns\n0 {origin + 500_000_000}\n"
                                f"10 {origin + 900_000_000}\n20 {origin + 1_500_000_000}\n")
            write("odom.candump", "(1700000000.100000) can0 311#00\n"
                                  "(1700000001.200000) can0 311#01\n")
            write("gt.tum", "# t x y\n1700000000.5 0 0 0 0 0 0 1\n1700000001.5 1 0 0 0 0 0 1\n")
            write("labels.csv", "stamp_s,degenerate,eigen_ratio\n1700000000.9,0,0.5\n"
                                "1700000001.1,1,0.01\n")
            meta = hil.truncate_replay(src, dst, 1.0)
            self.assertEqual(meta["duration_s"], "1.000000000")
            with open(os.path.join(dst, "m10p.bin"), "rb") as handle:
                self.assertEqual(len(handle.read()), 20)  # the third packet starts at byte 20
            self.assertEqual(len(hil.read_index(os.path.join(dst, "m10p.index"))), 2)
            for name, kept in (("odom.candump", 1), ("gt.tum", 2), ("labels.csv", 2)):
                with open(os.path.join(dst, name), encoding="utf-8") as handle:
                    self.assertEqual(len(handle.read().splitlines()), kept, name)
            self.assertEqual(hil.read_meta(os.path.join(dst, "meta.txt"))["scans"], "3")


class ConfigTest(unittest.TestCase):
    SHIPPED = ("# top\n[lidar]\n# Default: \"serial\"\nsource = \"serial\"\n"
               "device = \"/dev/lidar\"   # udev name\n[odometry]\nsource = \"socketcan\"\n"
               "[slam]\ndoa = \"hessian\"\n")

    def test_replaces_keys_and_inserts_missing_ones_in_their_table(self):
        text = hil.board_config(self.SHIPPED, {("lidar", "device"): '"/dev/ttyUSB0"',
                                               ("odometry", "interface"): '"vcan0"'})
        lines = text.splitlines()
        self.assertIn('device = "/dev/ttyUSB0"', lines)
        self.assertNotIn("/dev/lidar", text)
        self.assertEqual(lines[lines.index("[odometry]") + 1], 'interface = "vcan0"')
        self.assertEqual(hil.config_value(text, "odometry", "interface", ""), "vcan0")
        self.assertEqual(hil.config_value(text, "slam", "doa", "off"), "hessian")
        self.assertEqual(hil.config_value(text, "slam", "missing", "dflt"), "dflt")

    def test_unknown_table_is_an_error(self):
        with self.assertRaises(hil.Failure):
            hil.board_config(self.SHIPPED, {("nosuch", "key"): "1"})


class TrajectoryCompareTest(unittest.TestCase):
    @staticmethod
    def write(poses):
        handle = tempfile.NamedTemporaryFile("w", suffix=".tum", delete=False)
        for t, x, y, yaw in poses:
            handle.write(f"{t:.6f} {x} {y} 0 0 0 {math.sin(yaw / 2)} {math.cos(yaw / 2)}\n")
        handle.close()
        return handle.name

    def test_identical_is_zero_and_an_offset_is_measured(self):
        reference = [(i * 0.1, 0.03 * i, 0.0, 0.01 * i) for i in range(100)]
        path = self.write(reference)
        try:
            read = trajectory_compare.read_tum(path)
        finally:
            os.unlink(path)
        self.assertAlmostEqual(read[10][3], 0.1, places=6)
        same = trajectory_compare.compare(read, read)
        self.assertAlmostEqual(same["rmse_m"], 0.0, places=9)
        shifted = [(t, x, y + 0.02, yaw) for t, x, y, yaw in read]
        stats = trajectory_compare.compare(shifted, read)
        self.assertAlmostEqual(stats["rmse_m"], 0.02, places=6)
        self.assertAlmostEqual(stats["max_m"], 0.02, places=6)
        self.assertEqual(stats["compared"], 100)

    def test_interpolates_between_reference_poses_and_counts_outside(self):
        reference = [(0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0)]
        tested = [(0.5, 0.5, 0.0, 0.0), (2.0, 5.0, 0.0, 0.0)]
        stats = trajectory_compare.compare(tested, reference)
        self.assertEqual((stats["compared"], stats["outside"]), (1, 1))
        self.assertAlmostEqual(stats["rmse_m"], 0.0, places=9)
        moved = trajectory_compare.shift(tested, 0.25)
        self.assertAlmostEqual(trajectory_compare.compare(moved, reference)["rmse_m"], 0.25)

    def test_anchor_moves_map_poses_into_the_world_frame(self):
        poses = [(0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0)]
        world = trajectory_compare.anchor(poses, (1.0, 2.0, math.pi / 2))
        self.assertAlmostEqual(world[1][1], 1.0)
        self.assertAlmostEqual(world[1][2], 3.0)
        self.assertAlmostEqual(world[1][3], math.pi / 2)

    def test_yaw_difference_wraps(self):
        reference = [(0.0, 0, 0, math.pi - 0.01), (1.0, 0, 0, math.pi - 0.01)]
        tested = [(0.5, 0, 0, -math.pi + 0.01)]
        self.assertAlmostEqual(trajectory_compare.compare(tested, reference)["max_yaw_deg"],
                               math.degrees(0.02), places=6)


if __name__ == "__main__":
    unittest.main()

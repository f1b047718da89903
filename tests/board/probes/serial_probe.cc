// doa-board-serial-probe: proves the emulated FTDI adapter before the real lidar driver runs on
// it. Opens the port through libserialport as the daemon does on the robot (500000 8N1, no flow
// control), prints "DOA-BOARD ready serial-probe" so the host starts feeding, reads until the
// expected byte count or an idle timeout, and prints count, CRC-32 (zlib) and the observed rate,
// which the host compares with what it sent.
#include <libserialport.h>
#include <time.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/command_line.h"

namespace {

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int Fail(const std::string& port, const std::string& what) {
  char* message = sp_last_error_message();
  std::printf("DOA-BOARD serial-probe result=fail port=%s error=\"%s: %s\"\n", port.c_str(),
              what.c_str(), message != nullptr ? message : "?");
  sp_free_error_message(message);
  std::fflush(stdout);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string port_name = "/dev/ttyUSB0";
  long expected_bytes = 0;
  int baud = 500000;
  unsigned idle_timeout_ms = 3000;
  CLI::App app{
      "Proves the guest's USB-serial plumbing: libserialport reads the bytes the host "
      "sends, counted and CRC-32 checked.",
      "doa-board-serial-probe"};
  app.add_option("--port", port_name, "the serial port")->capture_default_str();
  app.add_option("--bytes", expected_bytes, "bytes the host sends")
      ->required()
      ->check(CLI::PositiveNumber);
  app.add_option("--baud", baud, "baud rate")->capture_default_str();
  app.add_option("--idle-timeout-ms", idle_timeout_ms, "give up after this long without a byte, ms")
      ->capture_default_str();
  if (std::optional<int> code = doa::cli::Parse(app, argc, argv)) return *code;

  sp_port* port = nullptr;
  if (sp_get_port_by_name(port_name.c_str(), &port) != SP_OK) return Fail(port_name, "lookup");
  if (sp_open(port, SP_MODE_READ) != SP_OK) return Fail(port_name, "open");
  if (sp_set_baudrate(port, baud) != SP_OK || sp_set_bits(port, 8) != SP_OK ||
      sp_set_parity(port, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(port, 1) != SP_OK ||
      sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) != SP_OK) {
    return Fail(port_name, "configure");
  }
  // Owned by the port structure (libserialport docs): not freed here.
  const char* description = sp_get_port_description(port);
  int usb_vid = 0;
  int usb_pid = 0;
  if (sp_get_port_transport(port) != SP_TRANSPORT_USB ||
      sp_get_port_usb_vid_pid(port, &usb_vid, &usb_pid) != SP_OK) {
    usb_vid = usb_pid = 0;
  }
  std::printf("DOA-BOARD ready serial-probe port=%s\n", port_name.c_str());
  std::fflush(stdout);

  std::array<unsigned char, 4096> buffer{};
  long total = 0;
  long reads = 0;
  uLong crc = crc32(0L, Z_NULL, 0);
  std::int64_t first_ns = 0;
  std::int64_t last_ns = 0;
  while (total < expected_bytes) {
    const std::size_t want = static_cast<std::size_t>(
        std::min<long>(static_cast<long>(buffer.size()), expected_bytes - total));
    const sp_return got = sp_blocking_read_next(port, buffer.data(), want, idle_timeout_ms);
    if (got < 0) return Fail(port_name, "read");
    if (got == 0) break;  // idle timeout: the host stopped sending
    last_ns = MonotonicNs();
    if (total == 0) first_ns = last_ns;
    crc = crc32(crc, buffer.data(), static_cast<uInt>(got));
    total += got;
    ++reads;
  }
  const double span_s = static_cast<double>(last_ns - first_ns) * 1e-9;
  const double rate_bps = span_s > 0 ? static_cast<double>(total) / span_s : 0.0;
  std::printf(
      "DOA-BOARD serial-probe result=%s port=%s description=\"%s\" usb_vid_pid=%04x:%04x "
      "baud=%d bytes=%ld expected=%ld reads=%ld crc32=%08lx rate_Bps=%.0f span_s=%.3f\n",
      total == expected_bytes ? "pass" : "fail", port_name.c_str(),
      description != nullptr ? description : "", usb_vid, usb_pid, baud, total, expected_bytes,
      reads, crc, rate_bps, span_s);
  sp_close(port);
  sp_free_port(port);
  return total == expected_bytes ? 0 : 1;
}

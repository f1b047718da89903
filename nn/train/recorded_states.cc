#include "nn/train/recorded_states.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "common/atomic_file.h"

namespace doa::train {
namespace {

constexpr char kMagic[8] = {'D', 'O', 'A', 'S', 'T', 'A', 'T', '1'};
constexpr std::size_t kStateBytes = 2 * nn::kTokenInputs * sizeof(float) + 1;

void PutU32(std::string* out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
}

std::uint32_t GetU32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

void PutToken(std::string* out, const nn::TokenInput& token) {
  for (const float v : token.values) PutU32(out, std::bit_cast<std::uint32_t>(v));
}

void GetToken(const unsigned char* p, nn::TokenInput* token) {
  for (std::size_t i = 0; i < token->values.size(); ++i) {
    token->values[i] = std::bit_cast<float>(GetU32(p + 4 * i));
  }
}

}  // namespace

Status WriteRecordedStates(const std::string& path, const std::vector<RecordedState>& states) {
  std::string out(kMagic, sizeof kMagic);
  PutU32(&out, static_cast<std::uint32_t>(states.size()));
  for (const RecordedState& s : states) {
    PutToken(&out, s.observation.previous);
    PutToken(&out, s.observation.current);
    out.push_back(s.degenerate ? '\1' : '\0');
  }
  return WriteFileAtomically(path, out);
}

Result<std::vector<RecordedState>> ReadRecordedStates(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open recorded states"};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  std::string bytes(static_cast<std::size_t>(std::max<std::streamoff>(size, 0)), '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) {
    return Error{path + ": cannot read recorded states"};
  }
  if (bytes.size() < sizeof kMagic + 4 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    return Error{path + ": not a recorded-states file (magic DOASTAT1)"};
  }
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data()) + sizeof kMagic;
  const std::uint32_t count = GetU32(p);
  p += 4;
  const std::size_t expected = sizeof kMagic + 4 + static_cast<std::size_t>(count) * kStateBytes;
  if (bytes.size() != expected) {
    return Error{fmt::format("{}: count says {} states ({} bytes), the file has {} bytes", path,
                             count, expected, bytes.size())};
  }
  std::vector<RecordedState> states(count);
  for (RecordedState& s : states) {
    GetToken(p, &s.observation.previous);
    p += nn::kTokenInputs * sizeof(float);
    GetToken(p, &s.observation.current);
    p += nn::kTokenInputs * sizeof(float);
    if (*p > 1) return Error{fmt::format("{}: label byte {} is not 0 or 1", path, *p)};
    s.degenerate = *p == 1;
    ++p;
  }
  return states;
}

}  // namespace doa::train

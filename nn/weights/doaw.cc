#include "nn/weights/doaw.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "common/atomic_file.h"

namespace doa::nn {
namespace {

// Header field offsets (nn/README.md, "The .doaw format").
constexpr std::size_t kOffMagic = 0;
constexpr std::size_t kOffVersion = 4;
constexpr std::size_t kOffArchitecture = 8;
constexpr std::size_t kOffHeaderSize = 12;
constexpr std::size_t kOffNormalization = 16;
constexpr std::size_t kOffInputScale = 20;
constexpr std::size_t kOffScaleCount = 24;
constexpr std::size_t kOffScales = 28;
constexpr std::size_t kOffTensorCount = 92;
constexpr std::size_t kOffPayloadOffset = 96;
constexpr std::size_t kOffPayloadSize = 104;
constexpr std::size_t kOffPayloadCrc = 112;
constexpr std::size_t kOffTableCrc = 116;
constexpr std::size_t kOffReserved = 120;
// Table entry field offsets.
constexpr std::size_t kEntryName = 0;
constexpr std::size_t kEntryDType = 48;
constexpr std::size_t kEntryRank = 52;
constexpr std::size_t kEntryDims = 56;
constexpr std::size_t kEntryOffset = 72;

std::uint64_t ReadLe(std::span<const std::uint8_t> b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}
std::uint32_t ReadU32(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint32_t>(ReadLe(b, at, 4));
}
std::uint64_t ReadU64(std::span<const std::uint8_t> b, std::size_t at) { return ReadLe(b, at, 8); }

void WriteLe(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

std::uint64_t AlignUp(std::uint64_t v) {
  return (v + kDoawAlignment - 1) / kDoawAlignment * kDoawAlignment;
}

std::string Hex(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

Error Fail(const std::string& message) { return Error{"doaw: " + message}; }

std::uint32_t TableCrc(std::span<const std::uint8_t> bytes, std::uint32_t tensor_count) {
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, bytes.data(), static_cast<uInt>(kOffTableCrc));
  crc = crc32(crc, bytes.data() + kDoawHeaderBytes,
              static_cast<uInt>(std::size_t{tensor_count} * kDoawTableEntryBytes));
  return static_cast<std::uint32_t>(crc);
}

// Number of elements of a shape, or 0 if it overflows 2^40 (far beyond any tensor here).
std::uint64_t ElementCount(const std::vector<std::uint32_t>& shape) {
  std::uint64_t count = 1;
  for (const std::uint32_t d : shape) {
    count *= d;
    if (count > (std::uint64_t{1} << 40)) return 0;
  }
  return count;
}

std::string ShapeText(const std::vector<std::uint32_t>& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ",";
    text += std::to_string(shape[i]);
  }
  return text + "]";
}

bool ValidName(std::string_view name) {
  if (name.empty() || name.size() > kDoawMaxNameBytes) return false;
  return std::all_of(name.begin(), name.end(), [](char c) { return c > ' ' && c < 127; });
}

bool KnownDType(std::uint32_t v) { return v >= 1 && v <= 4; }

Status CheckTensor(const DoawTensor& t, std::size_t index) {
  const std::string where = "tensor[" + std::to_string(index) + "] '" + t.name + "'";
  if (!ValidName(t.name)) return Fail("tensor[" + std::to_string(index) + "].name is invalid");
  if (t.shape.empty() || t.shape.size() > kDoawMaxRank) {
    return Fail(where + ".rank " + std::to_string(t.shape.size()) + " is not in 1.." +
                std::to_string(kDoawMaxRank));
  }
  const std::uint64_t count = ElementCount(t.shape);
  if (count == 0) return Fail(where + ".shape " + ShapeText(t.shape) + " is empty or overflows");
  if (t.data.size() != count * DTypeBytes(t.dtype)) {
    return Fail(where + " has " + std::to_string(t.data.size()) + " bytes, shape " +
                ShapeText(t.shape) + " of " + DTypeName(t.dtype) + " needs " +
                std::to_string(count * DTypeBytes(t.dtype)));
  }
  return Status::Ok();
}

}  // namespace

std::size_t DTypeBytes(DType dtype) {
  switch (dtype) {
    case DType::kF32:
      return 4;
    case DType::kF16:
      return 2;
    case DType::kI8:
      return 1;
    case DType::kI32:
      return 4;
  }
  return 0;
}

const char* DTypeName(DType dtype) {
  switch (dtype) {
    case DType::kF32:
      return "f32";
    case DType::kF16:
      return "f16";
    case DType::kI8:
      return "i8";
    case DType::kI32:
      return "i32";
  }
  return "?";
}

const DoawTensor* DoawFile::Find(const std::string& name) const {
  for (const DoawTensor& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::uint32_t Crc32(std::span<const std::uint8_t> bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t chunk = std::min<std::size_t>(bytes.size() - done, 1U << 30);
    crc = crc32(crc, bytes.data() + done, static_cast<uInt>(chunk));
    done += chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

Result<std::vector<std::uint8_t>> SerializeDoaw(const DoawFile& file) {
  const DoawHeader& h = file.header;
  if (h.activation_scales.size() > kDoawMaxActivationScales) {
    return Fail("header.activation_scale_count " + std::to_string(h.activation_scales.size()) +
                " exceeds " + std::to_string(kDoawMaxActivationScales));
  }
  if (file.tensors.size() > kDoawMaxTensors) {
    return Fail("header.tensor_count " + std::to_string(file.tensors.size()) + " exceeds " +
                std::to_string(kDoawMaxTensors));
  }
  for (std::size_t i = 0; i < file.tensors.size(); ++i) {
    if (Status s = CheckTensor(file.tensors[i], i); !s) return s.error();
    for (std::size_t j = 0; j < i; ++j) {
      if (file.tensors[j].name == file.tensors[i].name) {
        return Fail("tensor[" + std::to_string(i) + "].name '" + file.tensors[i].name +
                    "' is a duplicate");
      }
    }
  }
  const auto count = static_cast<std::uint32_t>(file.tensors.size());
  const std::uint64_t payload_offset =
      AlignUp(kDoawHeaderBytes + std::uint64_t{count} * kDoawTableEntryBytes);
  std::vector<std::uint64_t> offsets;
  std::uint64_t end = 0;
  for (const DoawTensor& t : file.tensors) {
    const std::uint64_t at = AlignUp(end);
    offsets.push_back(at);
    end = at + t.data.size();
  }
  std::vector<std::uint8_t> out(payload_offset + end, 0);
  std::copy(kDoawMagic.begin(), kDoawMagic.end(), out.begin() + kOffMagic);
  WriteLe(out, kOffVersion, h.version, 4);
  WriteLe(out, kOffArchitecture, h.architecture_id, 4);
  WriteLe(out, kOffHeaderSize, kDoawHeaderBytes, 4);
  WriteLe(out, kOffNormalization, h.normalization_id, 4);
  WriteLe(out, kOffInputScale, std::bit_cast<std::uint32_t>(h.input_scale_per_m), 4);
  WriteLe(out, kOffScaleCount, h.activation_scales.size(), 4);
  for (std::size_t i = 0; i < h.activation_scales.size(); ++i) {
    WriteLe(out, kOffScales + 4 * i, std::bit_cast<std::uint32_t>(h.activation_scales[i]), 4);
  }
  WriteLe(out, kOffTensorCount, count, 4);
  WriteLe(out, kOffPayloadOffset, payload_offset, 8);
  WriteLe(out, kOffPayloadSize, end, 8);
  for (std::size_t i = 0; i < file.tensors.size(); ++i) {
    const DoawTensor& t = file.tensors[i];
    const std::size_t entry = kDoawHeaderBytes + i * kDoawTableEntryBytes;
    std::copy(t.name.begin(), t.name.end(),
              out.begin() + static_cast<std::ptrdiff_t>(entry + kEntryName));
    WriteLe(out, entry + kEntryDType, static_cast<std::uint32_t>(t.dtype), 4);
    WriteLe(out, entry + kEntryRank, t.shape.size(), 4);
    for (std::size_t d = 0; d < t.shape.size(); ++d)
      WriteLe(out, entry + kEntryDims + 4 * d, t.shape[d], 4);
    WriteLe(out, entry + kEntryOffset, offsets[i], 8);
    std::copy(t.data.begin(), t.data.end(),
              out.begin() + static_cast<std::ptrdiff_t>(payload_offset + offsets[i]));
  }
  const std::span<const std::uint8_t> all(out);
  WriteLe(out, kOffPayloadCrc, Crc32(all.subspan(payload_offset)), 4);
  WriteLe(out, kOffTableCrc, TableCrc(out, count), 4);
  return out;
}

Result<DoawFile> ParseDoaw(std::span<const std::uint8_t> b) {
  if (b.size() < kDoawHeaderBytes) {
    return Fail("truncated: file has " + std::to_string(b.size()) + " bytes, the header needs " +
                std::to_string(kDoawHeaderBytes));
  }
  if (!std::equal(kDoawMagic.begin(), kDoawMagic.end(), b.begin())) {
    return Fail("header.magic is not 'DOAW' (not a .doaw file)");
  }
  DoawFile file;
  DoawHeader& h = file.header;
  h.version = ReadU32(b, kOffVersion);
  if (h.version == 0) return Fail("header.version 0 is invalid");
  if (h.version > kDoawVersion) {
    return Fail("header.version " + std::to_string(h.version) + " is newer than this reader (" +
                std::to_string(kDoawVersion) + ")");
  }
  h.architecture_id = ReadU32(b, kOffArchitecture);
  if (const std::uint32_t size = ReadU32(b, kOffHeaderSize); size != kDoawHeaderBytes) {
    return Fail("header.header_size " + std::to_string(size) + " is not " +
                std::to_string(kDoawHeaderBytes));
  }
  h.normalization_id = ReadU32(b, kOffNormalization);
  h.input_scale_per_m = std::bit_cast<float>(ReadU32(b, kOffInputScale));
  const std::uint32_t scale_count = ReadU32(b, kOffScaleCount);
  if (scale_count > kDoawMaxActivationScales) {
    return Fail("header.activation_scale_count " + std::to_string(scale_count) + " exceeds " +
                std::to_string(kDoawMaxActivationScales));
  }
  for (std::uint32_t i = 0; i < scale_count; ++i) {
    h.activation_scales.push_back(
        std::bit_cast<float>(ReadU32(b, kOffScales + 4 * std::size_t{i})));
  }
  const std::uint32_t count = ReadU32(b, kOffTensorCount);
  if (count > kDoawMaxTensors) {
    return Fail("header.tensor_count " + std::to_string(count) + " exceeds " +
                std::to_string(kDoawMaxTensors));
  }
  if (ReadU64(b, kOffReserved) != 0) return Fail("header.reserved is not zero");
  const std::uint64_t table_end = kDoawHeaderBytes + std::uint64_t{count} * kDoawTableEntryBytes;
  const std::uint64_t payload_offset = ReadU64(b, kOffPayloadOffset);
  const std::uint64_t payload_size = ReadU64(b, kOffPayloadSize);
  if (payload_offset % kDoawAlignment != 0) {
    return Fail("header.payload_offset " + std::to_string(payload_offset) +
                " is not a multiple of " + std::to_string(kDoawAlignment));
  }
  if (payload_offset < table_end) {
    return Fail("header.payload_offset " + std::to_string(payload_offset) +
                " overlaps the tensor table (ends at " + std::to_string(table_end) + ")");
  }
  if (payload_offset > b.size() || payload_size > b.size() - payload_offset) {
    return Fail("truncated: header.payload_offset + header.payload_size = " +
                (payload_size > UINT64_MAX - payload_offset
                     ? std::string("overflow")
                     : std::to_string(payload_offset + payload_size)) +
                " bytes, file has " + std::to_string(b.size()));
  }
  if (payload_offset + payload_size != b.size()) {
    return Fail(std::to_string(b.size() - payload_offset - payload_size) +
                " trailing bytes after the payload (header.payload_size " +
                std::to_string(payload_size) + ")");
  }
  if (const std::uint32_t stored = ReadU32(b, kOffTableCrc), computed = TableCrc(b, count);
      stored != computed) {
    return Fail("header.table_crc32 " + Hex(stored) + " does not match the header and table (" +
                Hex(computed) + ")");
  }
  struct Extent {
    std::uint64_t begin;
    std::uint64_t end;
    std::size_t index;
  };
  std::vector<Extent> extents;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t entry = kDoawHeaderBytes + std::size_t{i} * kDoawTableEntryBytes;
    const std::string field = "tensor[" + std::to_string(i) + "]";
    const auto* name_begin = reinterpret_cast<const char*>(b.data() + entry + kEntryName);
    const std::size_t name_length = strnlen(name_begin, kDoawMaxNameBytes + 1);
    if (name_length > kDoawMaxNameBytes) return Fail(field + ".name is not NUL-terminated");
    DoawTensor t;
    t.name.assign(name_begin, name_length);
    if (!ValidName(t.name)) return Fail(field + ".name is empty or not printable ASCII");
    for (std::size_t k = entry + kEntryName + name_length; k < entry + kEntryDType; ++k) {
      if (b[k] != 0) return Fail(field + ".name has bytes after its NUL terminator");
    }
    if (file.Find(t.name) != nullptr) return Fail(field + ".name '" + t.name + "' is a duplicate");
    const std::string where = field + " '" + t.name + "'";
    const std::uint32_t dtype = ReadU32(b, entry + kEntryDType);
    if (!KnownDType(dtype)) return Fail(where + ".dtype " + std::to_string(dtype) + " is unknown");
    t.dtype = static_cast<DType>(dtype);
    const std::uint32_t rank = ReadU32(b, entry + kEntryRank);
    if (rank == 0 || rank > kDoawMaxRank) {
      return Fail(where + ".rank " + std::to_string(rank) + " is not in 1.." +
                  std::to_string(kDoawMaxRank));
    }
    for (std::uint32_t d = 0; d < kDoawMaxRank; ++d) {
      const std::uint32_t dim = ReadU32(b, entry + kEntryDims + 4 * std::size_t{d});
      if (d < rank && dim == 0) return Fail(where + ".shape[" + std::to_string(d) + "] is 0");
      if (d >= rank && dim != 0) {
        return Fail(where + ".shape[" + std::to_string(d) + "] is set beyond rank " +
                    std::to_string(rank));
      }
      if (d < rank) t.shape.push_back(dim);
    }
    const std::uint64_t elements = ElementCount(t.shape);
    if (elements == 0) return Fail(where + ".shape " + ShapeText(t.shape) + " overflows");
    const std::uint64_t bytes = elements * DTypeBytes(t.dtype);
    const std::uint64_t offset = ReadU64(b, entry + kEntryOffset);
    if (offset % kDoawAlignment != 0) {
      return Fail(where + ".offset " + std::to_string(offset) + " is not a multiple of " +
                  std::to_string(kDoawAlignment));
    }
    if (offset > payload_size || bytes > payload_size - offset) {
      return Fail(where + " (offset " + std::to_string(offset) + ", " + std::to_string(bytes) +
                  " bytes) runs past the payload (" + std::to_string(payload_size) + " bytes)");
    }
    extents.push_back({offset, offset + bytes, i});
    file.tensors.push_back(std::move(t));
  }
  std::sort(extents.begin(), extents.end(),
            [](const Extent& x, const Extent& y) { return x.begin < y.begin; });
  for (std::size_t k = 1; k < extents.size(); ++k) {
    if (extents[k].begin < extents[k - 1].end) {
      return Fail("tensor[" + std::to_string(extents[k].index) + "] overlaps tensor[" +
                  std::to_string(extents[k - 1].index) + "]");
    }
  }
  const std::span<const std::uint8_t> payload = b.subspan(payload_offset, payload_size);
  if (const std::uint32_t stored = ReadU32(b, kOffPayloadCrc), computed = Crc32(payload);
      stored != computed) {
    return Fail("header.payload_crc32 " + Hex(stored) + " does not match the payload (" +
                Hex(computed) + ")");
  }
  for (const Extent& e : extents) {
    const auto first = payload.begin() + static_cast<std::ptrdiff_t>(e.begin);
    const auto last = payload.begin() + static_cast<std::ptrdiff_t>(e.end);
    file.tensors[e.index].data.assign(first, last);
  }
  return file;
}

Result<DoawFile> ReadDoawFile(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return Fail("cannot open " + path + ": " + ec.message());
  // Read nothing larger than a network can be (the DOA agent is ~0.5 MB): a wrong path to a
  // huge file must not allocate its size.
  if (size > kMaxDoawFileBytes) {
    return Fail(path + " is " + std::to_string(size) + " bytes, more than a .doaw file can be (" +
                std::to_string(kMaxDoawFileBytes) + ")");
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) return Fail("cannot read " + path);
  Result<DoawFile> file = ParseDoaw(bytes);
  if (!file) return Error{file.error().message + " (in " + path + ")"};
  return file;
}

Status WriteDoawFile(const std::string& path, const DoawFile& file) {
  Result<std::vector<std::uint8_t>> bytes = SerializeDoaw(file);
  if (!bytes) return bytes.error();
  return WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()));
}

}  // namespace doa::nn

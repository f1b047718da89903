// The .doaw container and the network mapping: round trips, and every malformed file rejected
// with a message naming the field.
#include "nn/weights/doaw.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <utility>

#include "common/source_paths.h"
#include "nn/engine/normalize.h"
#include "nn/weights/half.h"
#include "nn/weights/network_file.h"
#include "tests/nn/doaw_crc_fixup.h"
#include "tests/nn/test_support.h"

namespace doa::nn {
namespace {

using ::testing::HasSubstr;

DoawFile SmallFile() {
  DoawFile file;
  file.header.architecture_id = 7;
  file.header.normalization_id = 1;
  file.header.input_scale_per_m = 10.0F;
  file.header.activation_scales = {0.5F, 0.25F};
  file.tensors.push_back({"a.weight", DType::kF32, {2, 3}, std::vector<std::uint8_t>(24, 1)});
  file.tensors.push_back({"b", DType::kI8, {5}, {1, 2, 3, 4, 5}});
  file.tensors.push_back({"c", DType::kI32, {1, 1, 2}, std::vector<std::uint8_t>(8, 9)});
  return file;
}

std::vector<std::uint8_t> Bytes(const DoawFile& file) {
  Result<std::vector<std::uint8_t>> bytes = SerializeDoaw(file);
  EXPECT_TRUE(bytes.ok()) << bytes.error().message;
  return *bytes;
}

using testing::FixDoawCrcs;

void PutU32(std::vector<std::uint8_t>* b, std::size_t at, std::uint32_t v) {
  testing::PutLe32(b, at, v);
}
void PutU64(std::vector<std::uint8_t>* b, std::size_t at, std::uint64_t v) {
  testing::PutLe64(b, at, v);
}
void FixCrcs(std::vector<std::uint8_t>* b) { FixDoawCrcs(b); }

std::string ParseError(const std::vector<std::uint8_t>& bytes) {
  Result<DoawFile> file = ParseDoaw(bytes);
  EXPECT_FALSE(file.ok());
  return file.ok() ? "" : file.error().message;
}

TEST(DoawTest, RoundTripsHeaderAndTensors) {
  const DoawFile file = SmallFile();
  const std::vector<std::uint8_t> bytes = Bytes(file);
  Result<DoawFile> back = ParseDoaw(bytes);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->header.architecture_id, 7U);
  EXPECT_EQ(back->header.activation_scales, file.header.activation_scales);
  ASSERT_EQ(back->tensors.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back->tensors[i].name, file.tensors[i].name);
    EXPECT_EQ(back->tensors[i].dtype, file.tensors[i].dtype);
    EXPECT_EQ(back->tensors[i].shape, file.tensors[i].shape);
    EXPECT_EQ(back->tensors[i].data, file.tensors[i].data);
  }
  EXPECT_EQ(Bytes(*back), bytes);
}

TEST(DoawTest, SeedCorpusIsTheWritersOutput) {
  // tests/fuzz/corpus/nn_doaw_fuzz/small.doaw is SmallFile() serialised: keep them in step.
  Result<DoawFile> seed = ReadDoawFile(std::string(doa::SourceDirectory()) +
                                       "/tests/fuzz/corpus/nn_doaw_fuzz/small.doaw");
  ASSERT_TRUE(seed.ok()) << seed.error().message;
  EXPECT_EQ(Bytes(*seed), Bytes(SmallFile()));
}

TEST(DoawTest, RejectsWrongMagic) {
  std::vector<std::uint8_t> b = Bytes(SmallFile());
  b[0] = 'X';
  EXPECT_THAT(ParseError(b), HasSubstr("header.magic"));
}

TEST(DoawTest, RejectsNewerVersion) {
  std::vector<std::uint8_t> b = Bytes(SmallFile());
  PutU32(&b, 4, 2);
  EXPECT_THAT(ParseError(b), HasSubstr("header.version 2 is newer"));
}

TEST(DoawTest, RejectsTruncationAnywhere) {
  const std::vector<std::uint8_t> b = Bytes(SmallFile());
  for (std::size_t size : {std::size_t{0}, std::size_t{100}, std::size_t{200}, b.size() - 1}) {
    const std::vector<std::uint8_t> cut(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(size));
    EXPECT_THAT(ParseError(cut), HasSubstr("truncated")) << "size " << size;
  }
}

TEST(DoawTest, RejectsTrailingBytes) {
  std::vector<std::uint8_t> b = Bytes(SmallFile());
  b.push_back(0);
  EXPECT_THAT(ParseError(b), HasSubstr("trailing bytes"));
}

TEST(DoawTest, RejectsBadCrcs) {
  std::vector<std::uint8_t> b = Bytes(SmallFile());
  b.back() ^= 0x01;  // payload
  EXPECT_THAT(ParseError(b), HasSubstr("header.payload_crc32"));
  b = Bytes(SmallFile());
  b[130] ^= 0x01;  // first table entry's name
  EXPECT_THAT(ParseError(b), HasSubstr("header.table_crc32"));
}

TEST(DoawTest, RejectsOverflowingCounts) {
  std::vector<std::uint8_t> b = Bytes(SmallFile());
  PutU32(&b, 92, 0xFFFFFFFFU);
  EXPECT_THAT(ParseError(b), HasSubstr("header.tensor_count 4294967295 exceeds"));
  b = Bytes(SmallFile());
  PutU32(&b, 24, 1000);
  EXPECT_THAT(ParseError(b), HasSubstr("header.activation_scale_count"));
  b = Bytes(SmallFile());
  PutU64(&b, 104, ~std::uint64_t{0} - 10);
  EXPECT_THAT(ParseError(b), HasSubstr("truncated"));
  b = Bytes(SmallFile());
  PutU32(&b, 128 + 56, 0xFFFFFFFFU);  // tensor[0].shape[0]
  PutU32(&b, 128 + 60, 0xFFFFFFFFU);
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr("tensor[0] 'a.weight'"));
}

TEST(DoawTest, RejectsMisalignment) {
  std::vector<std::uint8_t> b = Bytes(SmallFile());
  PutU64(&b, 128 + 80 + 72, 65);  // tensor[1].offset
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr("tensor[1] 'b'.offset 65 is not a multiple of 64"));
  b = Bytes(SmallFile());
  PutU64(&b, 96, 100);  // header.payload_offset
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr("header.payload_offset 100 is not a multiple of 64"));
}

TEST(DoawTest, RejectsBadTableEntries) {
  std::vector<std::uint8_t> b = Bytes(SmallFile());
  PutU32(&b, 128 + 48, 9);  // tensor[0].dtype
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr("tensor[0] 'a.weight'.dtype 9 is unknown"));
  b = Bytes(SmallFile());
  PutU32(&b, 128 + 52, 5);  // tensor[0].rank
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr(".rank 5"));
  b = Bytes(SmallFile());
  const std::string dup = "a.weight";
  std::copy(dup.begin(), dup.end(), b.begin() + 128 + 80);  // tensor[1].name = tensor[0]'s
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr("is a duplicate"));
  b = Bytes(SmallFile());
  PutU64(&b, 128 + 72, 64);  // tensor[0] overlaps tensor[1]
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr("overlaps"));
  b = Bytes(SmallFile());
  std::fill(b.begin() + 128, b.begin() + 128 + 48, 'x');  // name without NUL
  FixCrcs(&b);
  EXPECT_THAT(ParseError(b), HasSubstr("tensor[0].name is not NUL-terminated"));
}

// Issue 23 item 6: the reader allocated the file's size, whatever it was; a sparse 1 TB file
// made it throw std::bad_alloc. It refuses before allocating.
TEST(DoawTest, ReaderCapsWhatItAllocates) {
  const char* base = std::getenv("TMPDIR");
  const std::string path = std::string(base != nullptr ? base : "/tmp") + "/doaw-huge-" +
                           std::to_string(::getpid()) + ".doaw";
  { std::ofstream file(path, std::ios::binary); }
  std::error_code error;
  std::filesystem::resize_file(path, 1ULL << 40, error);  // sparse: no disk used
  if (error) GTEST_SKIP() << "cannot make a sparse 1 TB file here: " << error.message();
  Result<DoawFile> file = ReadDoawFile(path);
  std::filesystem::remove(path);
  ASSERT_FALSE(file.ok());
  EXPECT_NE(file.error().message.find("more than a .doaw file can be"), std::string::npos)
      << file.error().message;
}

TEST(DoawTest, WriterRejectsInconsistentTensors) {
  DoawFile file = SmallFile();
  file.tensors[1].data.pop_back();
  Result<std::vector<std::uint8_t>> bytes = SerializeDoaw(file);
  ASSERT_FALSE(bytes.ok());
  EXPECT_THAT(bytes.error().message, HasSubstr("tensor[1] 'b' has 4 bytes"));
}

TEST(HalfTest, EveryHalfRoundTripsThroughFloat) {
  for (std::uint32_t h = 0; h < 0x10000U; ++h) {
    const auto half = static_cast<std::uint16_t>(h);
    const float f = HalfToFloat(half);
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(HalfToFloat(FloatToHalf(f))));
      continue;
    }
    EXPECT_EQ(FloatToHalf(f), half) << std::hex << h;
  }
}

TEST(HalfTest, RoundsToNearestEven) {
  EXPECT_EQ(HalfToFloat(FloatToHalf(1.0F + 0x1p-11F)), 1.0F);  // tie to even (down)
  EXPECT_EQ(HalfToFloat(FloatToHalf(1.0F + 0x1p-11F + 0x1p-20F)), 1.0F + 0x1p-10F);
  EXPECT_EQ(HalfToFloat(FloatToHalf(65520.0F)), INFINITY);
  EXPECT_EQ(HalfToFloat(FloatToHalf(65519.0F)), 65504.0F);
  EXPECT_EQ(HalfToFloat(FloatToHalf(0x1p-25F)), 0.0F);  // tie to even (zero)
  EXPECT_EQ(HalfToFloat(FloatToHalf(0x1.8p-25F)), 0x1p-24F);
  std::mt19937 prng(42);
  std::uniform_real_distribution<float> uniform(-2.0F, 2.0F);
  for (int i = 0; i < 10000; ++i) {
    const float f = uniform(prng);
    EXPECT_LE(std::fabs(HalfToFloat(FloatToHalf(f)) - f), std::fabs(f) * 0x1p-11F + 0x1p-25F);
  }
}

class NetworkFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 prng(42);
    weights_ = testing::RandomNetwork(prng, testing::RandomTokenPairs(prng, 4));
  }
  std::string LoadError(const DoawFile& file) {
    Result<std::unique_ptr<NetworkWeights>> w = NetworkFromDoaw(file);
    EXPECT_FALSE(w.ok());
    return w.ok() ? "" : w.error().message;
  }
  std::unique_ptr<NetworkWeights> weights_;
};

TEST_F(NetworkFileTest, F32RoundTripIsExact) {
  Result<DoawFile> file = ParseDoaw(Bytes(NetworkToDoaw(*weights_)));
  ASSERT_TRUE(file.ok()) << file.error().message;
  Result<std::unique_ptr<NetworkWeights>> back = NetworkFromDoaw(*file);
  ASSERT_TRUE(back.ok()) << back.error().message;
  for (std::size_t l = 0; l < kLayers.size(); ++l) {
    const ConstLayerView a = Layer(std::as_const(*weights_), l);
    const ConstLayerView b = Layer(std::as_const(**back), l);
    EXPECT_TRUE(std::equal(a.weight.begin(), a.weight.end(), b.weight.begin())) << l;
    EXPECT_TRUE(std::equal(a.bias.begin(), a.bias.end(), b.bias.begin())) << l;
  }
  EXPECT_EQ((*back)->metadata.activation_scales, weights_->metadata.activation_scales);
  EXPECT_EQ((*back)->metadata.input_scale_per_m, 10.0F);
}

TEST_F(NetworkFileTest, CloudScaleNormalisationRoundTrips) {
  weights_->metadata.normalization_id = kCloudScaleNormalization;
  weights_->metadata.input_scale_per_m = kDefaultCloudScaleMaxPerM;
  Result<std::unique_ptr<NetworkWeights>> back =
      NetworkFromDoaw(*ParseDoaw(Bytes(NetworkToDoaw(*weights_))));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ((*back)->metadata.normalization_id, kCloudScaleNormalization);
  EXPECT_EQ((*back)->metadata.input_scale_per_m, kDefaultCloudScaleMaxPerM);
}

TEST_F(NetworkFileTest, F16HalvesTheFileAndRoundsEachWeight) {
  const std::vector<std::uint8_t> f32 = Bytes(NetworkToDoaw(*weights_, DType::kF32));
  const std::vector<std::uint8_t> f16 = Bytes(NetworkToDoaw(*weights_, DType::kF16));
  EXPECT_LT(f16.size(), f32.size() * 6 / 10);
  Result<std::unique_ptr<NetworkWeights>> back = NetworkFromDoaw(*ParseDoaw(f16));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ((*back)->fc2.weight[77], HalfToFloat(FloatToHalf(weights_->fc2.weight[77])));
}

TEST_F(NetworkFileTest, RejectsAnotherArchitectureOrNormalisation) {
  DoawFile file = NetworkToDoaw(*weights_);
  file.header.architecture_id = 2;
  EXPECT_THAT(LoadError(file), HasSubstr("header.architecture_id 2"));
  file = NetworkToDoaw(*weights_);
  file.header.normalization_id = 9;
  EXPECT_THAT(LoadError(file), HasSubstr("header.normalization_id 9"));
  file = NetworkToDoaw(*weights_);
  file.header.input_scale_per_m = -1.0F;
  EXPECT_THAT(LoadError(file), HasSubstr("header.input_scale_per_m"));
  file = NetworkToDoaw(*weights_);
  file.header.activation_scales.resize(3);
  EXPECT_THAT(LoadError(file), HasSubstr("header.activation_scale_count 3"));
  file = NetworkToDoaw(*weights_);
  file.header.activation_scales[4] = NAN;
  EXPECT_THAT(LoadError(file), HasSubstr("header.activation_scales[4]"));
}

TEST_F(NetworkFileTest, RejectsShapeMismatchMissingUnknownAndNonFinite) {
  DoawFile file = NetworkToDoaw(*weights_);
  for (DoawTensor& t : file.tensors) {
    if (t.name == "fc1.weight") t.shape = {128, 30, 2};
  }
  EXPECT_THAT(LoadError(file), HasSubstr("tensor 'fc1.weight'.shape [128,30,2] does not match "
                                         "the network's [128,60]"));
  file = NetworkToDoaw(*weights_);
  file.tensors.erase(file.tensors.begin() + 5);
  EXPECT_THAT(LoadError(file), HasSubstr("tensor 'fc2.bias' is missing"));
  file = NetworkToDoaw(*weights_);
  file.tensors.push_back({"extra", DType::kF32, {1}, {0, 0, 0, 0}});
  EXPECT_THAT(LoadError(file), HasSubstr("tensor 'extra' is not part of the DOA network"));
  file = NetworkToDoaw(*weights_);
  const auto nan_bits = std::bit_cast<std::uint32_t>(NAN);
  for (std::size_t k = 0; k < 4; ++k)
    file.tensors[2].data[8 + k] = static_cast<std::uint8_t>(nan_bits >> (8 * k));
  EXPECT_THAT(LoadError(file), HasSubstr("tensor 'fc1.weight' element 2 is not finite"));
  file = NetworkToDoaw(*weights_);
  file.tensors[0].dtype = DType::kI32;
  EXPECT_THAT(LoadError(file), HasSubstr("tensor 'pair.weight'.dtype i32 is not f32 or f16"));
}

}  // namespace
}  // namespace doa::nn

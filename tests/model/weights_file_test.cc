#include "model/weights_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

namespace uavcr::model {
namespace {

std::string U32(uint32_t v) {
  return std::string{static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff),
                     static_cast<char>((v >> 16) & 0xff), static_cast<char>((v >> 24) & 0xff)};
}

std::string F32(float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  return U32(bits);
}

bool BitEqual(const FeatureMatrix& a, const FeatureMatrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

NamedTensors OddTensors() {
  NamedTensors t;
  FeatureMatrix a(2, 3);
  a << 1.5f, -0.0f, std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max(),
      -std::numeric_limits<float>::infinity(), 3.0f;
  t["a.weight"] = a;
  FeatureMatrix b(1, 1);
  uint32_t nan_payload = 0x7fc12345;
  std::memcpy(b.data(), &nan_payload, 4);
  t["b"] = b;
  t["c.bias"] = FeatureMatrix::Random(17, 1);
  return t;
}

TEST(WeightsFileTest, LayoutIsLittleEndianAsDocumented) {
  NamedTensors t;
  FeatureMatrix m(1, 2);
  m << 1.0f, -2.0f;
  t["w"] = m;
  const auto bytes = SerializeWeights(t);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  const std::string expected =
      std::string("UAVCRW01") + U32(1) + U32(1) + "w" + U32(1) + U32(2) + F32(1.0f) + F32(-2.0f);
  EXPECT_EQ(*bytes, expected);
  // 1.0f is 0x3f800000: the last byte of its record is 0x3f.
  EXPECT_EQ(static_cast<unsigned char>((*bytes)[8 + 4 + 4 + 1 + 8 + 3]), 0x3f);
}

TEST(WeightsFileTest, RoundTripIsBitExact) {
  const NamedTensors t = OddTensors();
  const auto bytes = SerializeWeights(t);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  const auto parsed = ParseWeights(*bytes, "mem");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->size(), t.size());
  for (const auto& [name, m] : t) {
    ASSERT_TRUE(parsed->count(name)) << name;
    EXPECT_TRUE(BitEqual(parsed->at(name), m)) << name;
  }
  EXPECT_EQ(*SerializeWeights(*parsed), *bytes);
}

TEST(WeightsFileTest, FileRoundTripAndMissingFile) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "uavcr_weights";
  std::filesystem::create_directories(dir);
  const auto path = dir / "w.bin";
  const NamedTensors t = OddTensors();
  ASSERT_TRUE(WriteWeightsFile(path, t).ok());
  const auto read = ReadWeightsFile(path);
  ASSERT_TRUE(read.ok()) << read.status();
  for (const auto& [name, m] : t) EXPECT_TRUE(BitEqual(read->at(name), m)) << name;
  const auto missing = ReadWeightsFile(dir / "nope.bin");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("nope.bin"), std::string::npos);
  const auto directory = ReadWeightsFile(dir);
  EXPECT_FALSE(directory.ok());
}

TEST(WeightsFileTest, EveryTruncationIsRefusedAsDataLoss) {
  const auto bytes = SerializeWeights(OddTensors());
  ASSERT_TRUE(bytes.ok());
  for (size_t len = 0; len < bytes->size(); ++len) {
    const auto parsed = ParseWeights(std::string_view(*bytes).substr(0, len), "cut.bin");
    ASSERT_FALSE(parsed.ok()) << "length " << len;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kDataLoss) << "length " << len;
    EXPECT_NE(parsed.status().message().find("cut.bin"), std::string::npos);
  }
}

TEST(WeightsFileTest, TrailingBytesAreRefused) {
  const auto bytes = SerializeWeights(OddTensors());
  const auto parsed = ParseWeights(*bytes + "x", "f");
  EXPECT_EQ(parsed.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(parsed.status().message().find("trailing"), std::string::npos);
}

struct BadHeader {
  const char* what;
  std::string bytes;
  const char* message;
};

TEST(WeightsFileTest, LyingLengthsAreRefusedBeforeAllocating) {
  const std::string head = "UAVCRW01";
  const std::string one = U32(1);
  const BadHeader cases[] = {
      {"bad magic", "UAVCRW02" + U32(0), "not a weights file"},
      {"huge count", head + U32(0xffffffffu), "tensor count 4294967295"},
      {"zero name", head + one + U32(0) + std::string(20, 'a'), "name length 0"},
      {"huge name", head + one + U32(0x7fffffffu) + std::string(20, 'a'), "name length"},
      {"unprintable name", head + one + U32(1) + std::string(1, '\n') + one + one + F32(0),
       "non-printable"},
      {"zero rows", head + one + U32(1) + "w" + U32(0) + one + F32(0), "empty shape"},
      {"huge shape", head + one + U32(1) + "w" + U32(0xffffffffu) + U32(0xffffffffu) + F32(0),
       "4294967295x4294967295"},
      // Regression (found by the weights_file fuzzer): 2^31 x 2^31 x 4 bytes wraps to 0.
      {"wrapping shape",
       head + one + U32(4) + "a.wt" + U32(0x80000000u) + U32(0x80000000u) + F32(0),
       "2147483648x2147483648"},
      {"duplicate",
       head + U32(2) + U32(1) + "w" + one + one + F32(1) + U32(1) + "w" + one + one + F32(2),
       "duplicate"},
  };
  for (const BadHeader& c : cases) {
    const auto parsed = ParseWeights(c.bytes, "bad.bin");
    ASSERT_FALSE(parsed.ok()) << c.what;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kDataLoss) << c.what;
    EXPECT_NE(parsed.status().message().find(c.message), std::string::npos)
        << c.what << ": " << parsed.status();
  }
}

TEST(WeightsFileTest, AnySingleByteCorruptionParsesOrFailsCleanly) {
  const auto bytes = SerializeWeights(OddTensors());
  for (size_t i = 0; i < bytes->size(); ++i) {
    for (unsigned char x : {0x01, 0x80, 0xff}) {
      std::string corrupted = *bytes;
      corrupted[i] = static_cast<char>(corrupted[i] ^ x);
      const auto parsed = ParseWeights(corrupted, "flip");
      if (!parsed.ok()) {
        EXPECT_EQ(parsed.status().code(), absl::StatusCode::kDataLoss);
      }
    }
  }
}

TEST(WeightsFileTest, SerializeRefusesEmptyNamesAndTensors) {
  NamedTensors empty_name;
  empty_name[""] = FeatureMatrix::Zero(1, 1);
  EXPECT_EQ(SerializeWeights(empty_name).status().code(), absl::StatusCode::kInvalidArgument);
  NamedTensors empty_tensor;
  empty_tensor["w"] = FeatureMatrix(0, 3);
  EXPECT_EQ(SerializeWeights(empty_tensor).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace uavcr::model

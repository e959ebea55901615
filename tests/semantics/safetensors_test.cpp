#include "stem/semantics/safetensors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "test_util.h"

namespace stem {
namespace {

using test::errorOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A safetensors image from a header text and a data section.
std::vector<std::uint8_t> image(const std::string& header, const std::vector<std::uint8_t>& data,
                                std::uint64_t declared_size = 0) {
  const std::uint64_t n = declared_size ? declared_size : header.size();
  std::vector<std::uint8_t> out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(n >> (8 * i)));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), data.begin(), data.end());
  return out;
}

std::vector<std::uint8_t> f32Bytes(const std::vector<float>& values) {
  std::vector<std::uint8_t> out(values.size() * 4);
  std::memcpy(out.data(), values.data(), out.size());  // the test machine is little-endian
  return out;
}

std::vector<std::uint8_t> u16Bytes(const std::vector<std::uint16_t>& values) {
  std::vector<std::uint8_t> out;
  for (auto v : values) {
    out.push_back(static_cast<std::uint8_t>(v & 0xff));
    out.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  return out;
}

TEST(Safetensors, ParsesF32F16Bf16AndMetadata) {
  std::vector<std::uint8_t> data = f32Bytes({1.0f, -2.5f, 3.25f, 0.0f, 1e-3f, 7.0f});
  const auto half = u16Bytes({0x3c00, 0xc000, 0x3555, 0x0001, 0x7c00, 0xfbff});
  const auto bf16 = u16Bytes({0x3f80, 0xc020, 0x4049, 0x0000});
  data.insert(data.end(), half.begin(), half.end());
  data.insert(data.end(), bf16.begin(), bf16.end());
  const std::string header = R"({"__metadata__":{"format":"pt"},)"
                             R"("a":{"dtype":"F32","shape":[2,3],"data_offsets":[0,24]},)"
                             R"("h":{"dtype":"F16","shape":[6],"data_offsets":[24,36]},)"
                             R"("b":{"dtype":"BF16","shape":[2,1,2],"data_offsets":[36,44]},)"
                             R"("empty":{"dtype":"F32","shape":[0,4],"data_offsets":[44,44]}})";
  const semantics::SafetensorsFile file =
      semantics::SafetensorsFile::parse(image(header, data), "m.safetensors");
  EXPECT_EQ(file.metadata().at("format"), "pt");
  EXPECT_EQ(file.entries().size(), 4u);
  const semantics::FloatTensor a = file.tensor("a", {2, 3});
  EXPECT_THAT(a.shape, ElementsAre(2, 3));
  EXPECT_THAT(a.values, ElementsAre(1.0f, -2.5f, 3.25f, 0.0f, 1e-3f, 7.0f));
  const semantics::FloatTensor h = file.tensor("h");
  EXPECT_EQ(h.values[0], 1.0f);
  EXPECT_EQ(h.values[1], -2.0f);
  EXPECT_NEAR(h.values[2], 1.0f / 3.0f, 1e-4);
  EXPECT_EQ(h.values[3], std::ldexp(1.0f, -24));  // smallest subnormal
  EXPECT_EQ(h.values[4], std::numeric_limits<float>::infinity());
  EXPECT_EQ(h.values[5], -65504.0f);  // largest finite half
  const semantics::FloatTensor b = file.tensor("b", {2, 1, 2});
  EXPECT_THAT(b.values, ElementsAre(1.0f, -2.5f, 3.140625f, 0.0f));
  EXPECT_EQ(file.tensor("empty").numel(), 0u);
}

TEST(Safetensors, HalfConversionsRoundTripEveryFiniteValue) {
  EXPECT_TRUE(std::isnan(semantics::halfToFloat(0x7e00)));
  EXPECT_EQ(semantics::halfToFloat(0x8000), -0.0f);
  EXPECT_TRUE(std::signbit(semantics::halfToFloat(0x8000)));
  // Every normal half is exactly representable as float and monotone in its bit pattern.
  float previous = 0.0f;
  for (std::uint16_t bits = 0x0001; bits < 0x7c00; ++bits) {
    const float v = semantics::halfToFloat(bits);
    ASSERT_GT(v, previous) << bits;
    previous = v;
  }
  EXPECT_EQ(previous, 65504.0f);
  EXPECT_EQ(semantics::bfloat16ToFloat(0x7f80), std::numeric_limits<float>::infinity());
}

TEST(Safetensors, RejectsMalformedFiles) {
  const auto data = f32Bytes({1, 2, 3, 4});
  const std::string good = R"({"w":{"dtype":"F32","shape":[2,2],"data_offsets":[0,16]}})";
  auto parse = [](std::vector<std::uint8_t> bytes) {
    return errorOf([&] { semantics::SafetensorsFile::parse(std::move(bytes), "m.safetensors"); });
  };
  EXPECT_EQ(parse(image(good, data)), "<no error>");
  EXPECT_THAT(parse({1, 2, 3}), HasSubstr("m.safetensors: not a safetensors file"));
  EXPECT_THAT(parse(image(good, data, 1u << 20)), HasSubstr("exceeds the file"));
  EXPECT_THAT(parse(image(good, data, 0xffffffffffffull)), HasSubstr("header size"));
  // Truncated: data section shorter than the offsets say.
  auto truncated = image(good, data);
  truncated.resize(truncated.size() - 3);
  EXPECT_THAT(parse(truncated),
              HasSubstr("tensor w: data_offsets [0, 16] outside the data section of 13 bytes"));
  EXPECT_THAT(parse(image("{not json", data)), HasSubstr("header is not valid JSON"));
  EXPECT_THAT(parse(image("[1,2]", data)), HasSubstr("header must be a JSON object"));
  EXPECT_THAT(parse(image(R"({"w":{"shape":[4],"data_offsets":[0,16]}})", data)),
              HasSubstr("tensor w: missing string 'dtype'"));
  EXPECT_THAT(parse(image(R"({"w":{"dtype":"F32","data_offsets":[0,16]}})", data)),
              HasSubstr("missing list 'shape'"));
  EXPECT_THAT(parse(image(R"({"w":{"dtype":"F32","shape":[4]}})", data)),
              HasSubstr("data_offsets"));
  EXPECT_THAT(parse(image(R"({"w":{"dtype":"F32","shape":[-4],"data_offsets":[0,16]}})", data)),
              HasSubstr("non-negative"));
  EXPECT_THAT(parse(image(R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,16]}})", data)),
              HasSubstr("16 data bytes, but shape [3] of F32 needs 12"));
  EXPECT_THAT(parse(image(R"({"w":{"dtype":"F16","shape":[4],"data_offsets":[0,16]}})", data)),
              HasSubstr("needs 8"));
  EXPECT_THAT(parse(image(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})", data)),
              HasSubstr("outside the data section"));
  EXPECT_THAT(parse(image(R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,12]},)"
                          R"("b":{"dtype":"F32","shape":[2],"data_offsets":[8,16]}})",
                          data)),
              HasSubstr("overlap"));
  EXPECT_THAT(parse(image(R"({"__metadata__":{"x":1}})", data)), HasSubstr("__metadata__.x"));
}

TEST(Safetensors, UnsupportedDtypesMissingTensorsAndShapes) {
  const auto data = f32Bytes({1, 2, 3, 4, 5, 6, 7, 8});
  const semantics::SafetensorsFile file = semantics::SafetensorsFile::parse(
      image(R"({"i":{"dtype":"I32","shape":[4],"data_offsets":[0,16]},)"
            R"("w":{"dtype":"F32","shape":[2,2],"data_offsets":[16,32]}})",
            data),
      "m.safetensors");
  EXPECT_THAT(
      errorOf([&] { file.tensor("i"); }),
      HasSubstr("m.safetensors: tensor i: dtype I32 is not supported (accepted: F32, F16, BF16)"));
  EXPECT_THAT(errorOf([&] { file.tensor("x"); }), HasSubstr("m.safetensors: tensor x is missing"));
  EXPECT_THAT(file.tensor("w").values, ElementsAre(5, 6, 7, 8));
  EXPECT_THAT(errorOf([&] { file.tensor("w", {4}); }),
              HasSubstr("tensor w: shape [2, 2], expected [4]"));
  EXPECT_THAT(errorOf([] { semantics::SafetensorsFile::load("/nonexistent/model.safetensors"); }),
              HasSubstr("/nonexistent/model.safetensors: cannot open"));
}

TEST(Safetensors, LoadsTheTinyBertFixture) {
  const semantics::SafetensorsFile file =
      semantics::SafetensorsFile::load(test::semanticsData("tiny_bert/model.safetensors"));
  EXPECT_EQ(file.metadata().at("generator"), "scripts/make_tiny_bert.py");
  EXPECT_THAT(file.entry("bert.embeddings.word_embeddings.weight").shape, ElementsAre(52, 32));
  EXPECT_EQ(file.tensor("bert.encoder.layer.1.intermediate.dense.weight").numel(), 64u * 32u);
}

}  // namespace
}  // namespace stem

#include "stem/semantics/glove_encoder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "stem/semantics/priority_inference.h"
#include "test_util.h"

namespace stem {
namespace {

using test::errorOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kTinyJson = test::semanticsData("glove_tiny.json");

std::string tempPath(const std::string& name) {
  return (fs::path(::testing::TempDir()) / name).string();
}

TEST(GloveEncoder, LoadsThePackageFormatFromJson) {
  const semantics::GloveEncoder glove = semantics::GloveEncoder::loadJson(kTinyJson);
  EXPECT_EQ(glove.dimension(), 4);
  EXPECT_EQ(glove.size(), 10u);
  // The norm and index entries of the package format are not part of the vector.
  EXPECT_THAT(glove.vector("blood"), ElementsAre(2.0f, 1.0f, 0.0f, 0.0f));
  EXPECT_THAT(glove.vector("the"), ElementsAre(0.0f, 0.0f, 0.0f, 1.0f));
  EXPECT_THAT(glove.vector("cafe"), ElementsAre(0.5f, 0.5f, 0.5f, 0.5f));
  EXPECT_TRUE(glove.vector("zebra").empty());
  EXPECT_TRUE(glove.vector("Blood").empty());  // lookups are exact; phrases are lower-cased
  EXPECT_TRUE(glove.vector("").empty());
}

TEST(GloveEncoder, ConvertedBinaryEqualsJson) {
  const std::string binary = tempPath("stem_glove_tiny.bin");
  const auto stats = semantics::GloveEncoder::convertJson(kTinyJson, binary);
  EXPECT_EQ(stats.words, 10u);
  EXPECT_EQ(stats.dimensions, 4);
  const semantics::GloveEncoder mapped = semantics::GloveEncoder::open(binary);
  const semantics::GloveEncoder parsed = semantics::GloveEncoder::loadJson(kTinyJson);
  for (const char* word :
       {"the", "in", "human", "earthquake", "dog", "blood", "ball", "helmet", "rubble", "cafe"}) {
    const auto a = mapped.vector(word);
    const auto b = parsed.vector(word);
    ASSERT_EQ(a.size(), 4u) << word;
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << word;
  }
  // Moving keeps the mapping alive.
  semantics::GloveEncoder moved = std::move(const_cast<semantics::GloveEncoder&>(mapped));
  EXPECT_EQ(moved.vector("dog").size(), 4u);
  fs::remove(binary);
}

TEST(GloveEncoder, PhraseIsTheMeanOfKnownNonStopWords) {
  const semantics::GloveEncoder glove = semantics::GloveEncoder::loadJson(kTinyJson);
  // "in" is a stop word, "zebra" unknown, "!" punctuation; accents are stripped.
  const auto words = glove.analyze("Human in EARTHQUAKE, zebra! Café");
  EXPECT_THAT(words.used, ElementsAre("human", "earthquake", "cafe"));
  EXPECT_THAT(words.unknown, ElementsAre("zebra"));
  EXPECT_THAT(words.dropped, ElementsAre(",", "!", "in"));
  const Eigen::VectorXf e = glove.embed("human in earthquake");
  EXPECT_TRUE(e.isApprox(Eigen::Vector4f(1, 1, 0, 0)));
  // A phrase of stop words only uses them.
  EXPECT_TRUE(glove.embed("the").isApprox(Eigen::Vector4f(0, 0, 0, 1)));
  EXPECT_TRUE(glove.embed("in the").isApprox(Eigen::Vector4f(0, 0, 0.5, 0.5)));
  // Underscores split words (label names such as fire_extinguisher).
  EXPECT_TRUE(glove.embed("dog_blood").isApprox(Eigen::Vector4f(1.5, 1, 0, 0)));
}

TEST(GloveEncoder, PhrasesWithoutKnownWordsAreErrors) {
  const semantics::GloveEncoder glove = semantics::GloveEncoder::loadJson(kTinyJson);
  EXPECT_THAT(errorOf([&] { glove.embed(""); }), HasSubstr("phrase '' has no words"));
  EXPECT_THAT(errorOf([&] { glove.embed(" ?! "); }), HasSubstr("has no words"));
  EXPECT_THAT(
      errorOf([&] { glove.embed("zebra quagga"); }),
      HasSubstr("phrase 'zebra quagga' has no word with a vector (unknown: zebra, quagga)"));
  EXPECT_THAT(errorOf([&] { glove.embed("the zebra"); }), HasSubstr("unknown: zebra"));
}

TEST(GloveEncoder, MalformedFilesGiveClearErrors) {
  const std::string json = tempPath("stem_glove_bad.json");
  const std::string binary = tempPath("stem_glove_bad.bin");
  auto convert = [&](const std::string& text) {
    test::writeText(json, text);
    return errorOf([&] { semantics::GloveEncoder::convertJson(json, binary); });
  };
  EXPECT_THAT(convert(R"({"dimensions":2,"vectors":{"a":[1,2],"b":[1]}})"),
              HasSubstr("vectors.b: 1 numbers, expected 2"));
  EXPECT_THAT(convert(R"({"dimensions":2,"vectors":{"a":[1,2,3]}})"),
              HasSubstr("vectors have 3 numbers, expected dimensions = 2"));
  EXPECT_THAT(convert(R"({"dimensions":2,"vectors":{"a":[1,"x"]}})"),
              HasSubstr("vectors.a: expected numbers"));
  EXPECT_THAT(convert(R"({"dimensions":2,"vectors":{"a":[1,2]},"size":3})"),
              HasSubstr("'size' = 3 but 1 vectors"));
  EXPECT_THAT(convert(R"({"vectors":{"a":[1,2]}})"), HasSubstr("'dimensions' is missing"));
  EXPECT_THAT(convert(R"({"dimensions":2,"vectors":{}})"), HasSubstr("no word vectors"));
  EXPECT_THAT(convert(R"({"dimensions":2,"vectors":{"a":[1,2],"a":[3,4]}})"),
              HasSubstr("duplicate word 'a'"));
  EXPECT_THAT(convert(R"({"dimensions":2,"vectors":{"a":[1,2)"), HasSubstr("malformed JSON"));
  EXPECT_THAT(errorOf([] { semantics::GloveEncoder::loadJson("/nonexistent/g.json"); }),
              HasSubstr("/nonexistent/g.json: cannot open"));
  EXPECT_THAT(errorOf([] { semantics::GloveEncoder::open("/nonexistent/g.bin"); }),
              HasSubstr("/nonexistent/g.bin: cannot open"));
  // Truncated or foreign binary files.
  semantics::GloveEncoder::convertJson(kTinyJson, binary);
  auto bytes = test::readBytes(binary);
  bytes.pop_back();
  test::writeBytes(binary, bytes);
  EXPECT_THAT(errorOf([&] { semantics::GloveEncoder::open(binary); }),
              HasSubstr("truncated or corrupt"));
  test::writeText(binary, "definitely not a glove cache file");
  EXPECT_THAT(errorOf([&] { semantics::GloveEncoder::open(binary); }), HasSubstr("bad magic"));
  // openCached rebuilds an unreadable cache.
  bool converted = false;
  const semantics::GloveEncoder rebuilt =
      semantics::GloveEncoder::openCached(kTinyJson, binary, &converted);
  EXPECT_TRUE(converted);
  EXPECT_EQ(rebuilt.size(), 10u);
  semantics::GloveEncoder::openCached(kTinyJson, binary, &converted);
  EXPECT_FALSE(converted);
  EXPECT_THAT(errorOf([&] {
                semantics::GloveEncoder::openCached("/nonexistent/g.json", "/nonexistent/g.bin");
              }),
              HasSubstr("install-deps.sh"));
  fs::remove(json);
  fs::remove(binary);
}

// The real vectors of the npm package (installed by scripts/install-deps.sh). Converted once
// into the cache; skipped when the package is absent.
TEST(GloveEncoder, RealVectorsEarthquakeTable) {
  const std::string json = semantics::GloveEncoder::defaultJsonPath();
  if (!fs::exists(json)) {
    GTEST_SKIP() << "GloVe vectors not installed (" << json
                 << " missing; run scripts/install-deps.sh)";
  }
  const semantics::GloveEncoder glove =
      semantics::GloveEncoder::openCached(json, semantics::GloveEncoder::defaultBinaryPath());
  EXPECT_EQ(glove.dimension(), 100);
  EXPECT_GT(glove.size(), 300000u);
  const LabelSet labels = LabelSet::defaults();
  for (const auto& name : labels.names()) EXPECT_FALSE(glove.vector(name).empty()) << name;
  semantics::PriorityInferenceConfig config;
  config.context = "in earthquake";
  const semantics::PriorityInferenceResult result =
      semantics::inferPriorities(glove, labels, config);
  EXPECT_EQ(result.phrase, "human in earthquake");
  EXPECT_EQ(result.table.priority("human"), 8);
  // The extremes of the min-max scale are always reached.
  int lowest = 8, highest = 1;
  for (std::size_t i = 1; i < labels.size(); ++i) {
    lowest = std::min(lowest, result.table.priority(labels.name(i)));
    highest = std::max(highest, result.table.priority(labels.name(i)));
  }
  EXPECT_EQ(lowest, 1);
  EXPECT_EQ(highest, 8);
  // Semantics that any sensible embedding has: rubble (earthquake debris) and worker (a person)
  // are closer to "human in earthquake" than a ball or headphones.
  EXPECT_GT(result.similarities[*labels.find("rubble")], result.similarities[*labels.find("ball")]);
  EXPECT_GT(result.similarities[*labels.find("worker")],
            result.similarities[*labels.find("headphones")]);
}

}  // namespace
}  // namespace stem

#include "stem/semantics/priority_inference.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "stem/semantics/bert_encoder.h"
#include "stem/semantics/glove_encoder.h"
#include "test_util.h"

namespace stem {
namespace {

using test::errorOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// An encoder with fixed 2-d embeddings per phrase.
class TableEncoder : public semantics::TextEncoder {
 public:
  explicit TableEncoder(std::map<std::string, Eigen::Vector2f> table) : table_(std::move(table)) {}
  std::string name() const override { return "table"; }
  int dimension() const override { return 2; }
  Eigen::VectorXf embed(std::string_view phrase) const override {
    const auto it = table_.find(std::string(phrase));
    if (it == table_.end()) fail("TableEncoder: phrase '", phrase, "' unknown");
    return it->second;
  }

 private:
  std::map<std::string, Eigen::Vector2f> table_;
};

Eigen::Vector2f atAngle(double degrees) {
  const double r = degrees * M_PI / 180.0;
  return {static_cast<float>(std::cos(r)), static_cast<float>(std::sin(r))};
}

TEST(ScaleToPriorities, MinMaxFormulaWithHalfToEvenRounding) {
  // p = 1 + 7 (s - 0) / 1.
  EXPECT_THAT(semantics::scaleToPriorities({0.0, 1.0, 0.5, 0.25, 0.75}, 8),
              ElementsAre(1, 8, 4, 3, 6));
  // 1 + 7 * 0.5 = 4.5 -> 4 (even); 1 + 7 * 1.5/7 = 2.5 -> 2; 1 + 7 * 2.5/7 = 3.5 -> 4.
  EXPECT_THAT(semantics::scaleToPriorities({0.0, 3.5, 7.0, 1.5, 2.5}, 8),
              ElementsAre(1, 4, 8, 2, 4));
  // Scale invariance: the formula only sees relative positions.
  EXPECT_EQ(semantics::scaleToPriorities({-0.2, 0.1, 0.4}, 5),
            semantics::scaleToPriorities({10, 40, 70}, 5));
  EXPECT_THAT(semantics::scaleToPriorities({-0.2, 0.1, 0.4}, 5), ElementsAre(1, 3, 5));
  EXPECT_THAT(semantics::scaleToPriorities({0.3, 0.9}, 2), ElementsAre(1, 2));
}

TEST(ScaleToPriorities, TiesAndDegenerateScales) {
  // Equal scores get equal priorities.
  EXPECT_THAT(semantics::scaleToPriorities({0.2, 0.8, 0.2, 0.8, 0.5}, 8),
              ElementsAre(1, 8, 1, 8, 4));
  // No contrast: everything is 1.
  EXPECT_THAT(semantics::scaleToPriorities({0.4, 0.4, 0.4}, 8), ElementsAre(1, 1, 1));
  EXPECT_THAT(semantics::scaleToPriorities({0.9}, 8), ElementsAre(1));
  EXPECT_TRUE(semantics::scaleToPriorities({}, 8).empty());
  EXPECT_THAT(errorOf([] { semantics::scaleToPriorities({0.1, 0.2}, 1); }), HasSubstr("p_max = 1"));
  EXPECT_THAT(errorOf([] {
                semantics::scaleToPriorities({0.1, NAN}, 8);
              }),
              HasSubstr("not finite"));
}

TEST(Cosine, SimilarityAndSpearman) {
  EXPECT_NEAR(semantics::cosineSimilarity(Eigen::Vector2f(1, 0), Eigen::Vector2f(0, 3)), 0.0,
              1e-12);
  EXPECT_NEAR(semantics::cosineSimilarity(Eigen::Vector2f(1, 1), Eigen::Vector2f(2, 2)), 1.0, 1e-7);
  EXPECT_NEAR(semantics::cosineSimilarity(Eigen::Vector2f(1, 0), Eigen::Vector2f(-1, 0)), -1.0,
              1e-12);
  EXPECT_EQ(semantics::cosineSimilarity(Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 0)), 0.0);
  EXPECT_NEAR(semantics::spearmanCorrelation({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0, 1e-12);
  EXPECT_NEAR(semantics::spearmanCorrelation({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0, 1e-12);
  // Ties use average ranks: ranks a = (1.5, 1.5, 3), b = (1, 2, 3).
  EXPECT_NEAR(semantics::spearmanCorrelation({5, 5, 7}, {1, 2, 3}), 0.8660254037844386, 1e-12);
  EXPECT_TRUE(std::isnan(semantics::spearmanCorrelation({1, 1, 1}, {1, 2, 3})));
  EXPECT_THAT(errorOf([] {
                semantics::spearmanCorrelation({1, 2}, {1});
              }),
              HasSubstr("different length"));
}

TEST(InferPriorities, ScalesCosineSimilarityToTheTarget) {
  // Angles from the phrase direction 0 degrees: dog 10, blood 20, ball 80, wall 45.
  const TableEncoder encoder({{"human in earthquake", atAngle(0)},
                              {"human", atAngle(30)},
                              {"dog", atAngle(10)},
                              {"blood", atAngle(20)},
                              {"ball", atAngle(80)},
                              {"fire extinguisher", atAngle(45)}});
  const LabelSet labels({"human", "dog", "blood", "ball", "fire_extinguisher"});
  semantics::PriorityInferenceConfig config;
  config.target = "human";
  config.context = "  in earthquake ";
  const auto result = semantics::inferPriorities(encoder, labels, config);
  EXPECT_EQ(result.phrase, "human in earthquake");
  ASSERT_EQ(result.similarities.size(), 5u);
  EXPECT_TRUE(std::isnan(result.similarities[0]));
  EXPECT_NEAR(result.similarities[1], std::cos(10 * M_PI / 180), 1e-6);
  EXPECT_NEAR(result.similarities[4], std::cos(45 * M_PI / 180), 1e-6);
  // Expected by the formula from the cosines (computed here independently).
  std::vector<double> s = {std::cos(10 * M_PI / 180), std::cos(20 * M_PI / 180),
                           std::cos(80 * M_PI / 180), std::cos(45 * M_PI / 180)};
  const double lo = s[2], hi = s[0];
  std::vector<int> expected;
  for (double v : s)
    expected.push_back(static_cast<int>(std::nearbyint(1 + 7 * (v - lo) / (hi - lo))));
  EXPECT_EQ(result.table.priority("human"), 8);  // target = p_max (not its own similarity)
  EXPECT_EQ(result.table.priority("dog"), expected[0]);
  EXPECT_EQ(result.table.priority("blood"), expected[1]);
  EXPECT_EQ(result.table.priority("ball"), 1);
  EXPECT_EQ(result.table.priority("fire_extinguisher"), expected[3]);
  EXPECT_EQ(result.table.priority("dog"), 8);
  // The result is a table the YAML reader accepts.
  const auto back =
      semantics::PriorityTable::loadString(result.table.toYaml(), "inferred.yaml", labels);
  EXPECT_EQ(back.lookup(), result.table.lookup());
}

TEST(InferPriorities, BadInputs) {
  const TableEncoder encoder({{"human", atAngle(0)}, {"dog", atAngle(10)}});
  semantics::PriorityInferenceConfig config;
  config.p_max = 1;
  EXPECT_THAT(errorOf([&] {
                semantics::inferPriorities(encoder, LabelSet({"human", "dog"}), config);
              }),
              HasSubstr("PriorityInferenceConfig.p_max = 1"));
  config.p_max = 8;
  config.target = "cat";
  EXPECT_THAT(errorOf([&] {
                semantics::inferPriorities(encoder, LabelSet({"human", "dog"}), config);
              }),
              HasSubstr("target = 'cat': not a label"));
  config.target = " ";
  EXPECT_THAT(errorOf([&] {
                semantics::inferPriorities(encoder, LabelSet({"human", "dog"}), config);
              }),
              HasSubstr("PriorityInferenceConfig.target"));
  config.target = "human";
  EXPECT_THAT(errorOf([&] { semantics::inferPriorities(encoder, LabelSet({"human"}), config); }),
              HasSubstr("no label besides the target"));
  EXPECT_THAT(errorOf([&] {
                semantics::inferPriorities(encoder, LabelSet({"human", "dog", "zebra"}), config);
              }),
              HasSubstr("label 'zebra': TableEncoder: phrase 'zebra' unknown"));
  EXPECT_THAT(errorOf([] { LabelSet({"human", ""}); }), HasSubstr("empty label name"));
}

TEST(InferPriorities, WorksWithGloveAndBertFixtures) {
  const semantics::GloveEncoder glove =
      semantics::GloveEncoder::loadJson(test::semanticsData("glove_tiny.json"));
  const LabelSet labels({"human", "dog", "blood", "ball", "helmet", "rubble"});
  semantics::PriorityInferenceConfig config;
  config.context = "in earthquake";
  // Phrase = mean(human, earthquake) = (1, 1, 0, 0): dog (1,1,0,0) is identical (cos 1), helmet
  // (-1,0,1,0) has cos -0.5, the lowest.
  const auto result = semantics::inferPriorities(glove, labels, config);
  EXPECT_NEAR(result.similarities[1], 1.0, 1e-6);
  EXPECT_NEAR(result.similarities[4], -0.5, 1e-6);
  EXPECT_EQ(result.table.priority("dog"), 8);
  EXPECT_EQ(result.table.priority("helmet"), 1);
  // blood (2,1,0,0): cos = 3 / (sqrt 2 sqrt 5) = 0.9487 -> 1 + 7 * 1.4487 / 1.5 = 7.76 -> 8.
  EXPECT_EQ(result.table.priority("blood"), 8);
  // ball (0,0,1,1): cos 0 -> 1 + 7 * 0.5 / 1.5 = 3.33 -> 3; rubble (0,1,0,1): cos 0.5 -> 5.67 -> 6.
  EXPECT_EQ(result.table.priority("ball"), 3);
  EXPECT_EQ(result.table.priority("rubble"), 6);

  const LabelSet unknown({"human", "dog", "zebra"});
  EXPECT_THAT(errorOf([&] { semantics::inferPriorities(glove, unknown, config); }),
              HasSubstr("label 'zebra'"));

  const semantics::BertEncoder bert =
      semantics::BertEncoder::loadDirectory(test::semanticsData("tiny_bert"));
  const auto bert_result = semantics::inferPriorities(bert, labels, config);
  EXPECT_EQ(bert_result.table.priority("human"), 8);
  EXPECT_EQ(bert_result.phrase, "human in earthquake");
}

}  // namespace
}  // namespace stem

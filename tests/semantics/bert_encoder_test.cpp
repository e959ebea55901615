#include "stem/semantics/bert_encoder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "stem/semantics/safetensors.h"
#include "test_util.h"

namespace stem {
namespace {

using test::errorOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kTinyBert = test::semanticsData("tiny_bert");

nlohmann::json expectedCases() {
  std::ifstream in(kTinyBert + "/expected.json");
  return nlohmann::json::parse(in)["cases"];
}

// Copies the tiny model into a fresh temporary directory that a test may then break.
std::string copyOfTinyBert(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("stem_bert_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* file : {"config.json", "vocab.txt", "model.safetensors"}) {
    fs::copy_file(fs::path(kTinyBert) / file, dir / file);
  }
  return dir.string();
}

// Rewrites a safetensors file: renames tensors with `rename` and optionally converts F32 to BF16
// by truncation. Returns the converted float values per tensor for reference.
void rewriteSafetensors(const std::string& path,
                        const std::function<std::string(const std::string&)>& rename,
                        bool to_bf16) {
  const auto bytes = test::readBytes(path);
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | bytes[static_cast<std::size_t>(i)];
  const auto header =
      nlohmann::json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<long>(n));
  const std::size_t data_start = 8 + n;
  nlohmann::json out_header = nlohmann::json::object();
  std::vector<std::uint8_t> data;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") continue;
    const auto begin = entry["data_offsets"][0].get<std::size_t>();
    const auto end = entry["data_offsets"][1].get<std::size_t>();
    const std::size_t offset = data.size();
    for (std::size_t k = data_start + begin; k < data_start + end; k += 4) {
      if (to_bf16) {
        data.push_back(bytes[k + 2]);
        data.push_back(bytes[k + 3]);
      } else {
        data.insert(data.end(), bytes.begin() + static_cast<long>(k),
                    bytes.begin() + static_cast<long>(k) + 4);
      }
    }
    out_header[rename(name)] = {{"dtype", to_bf16 ? "BF16" : "F32"},
                                {"shape", entry["shape"]},
                                {"data_offsets", {offset, data.size()}}};
  }
  const std::string text = out_header.dump();
  std::vector<std::uint8_t> out;
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(text.size() >> (8 * i)));
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), data.begin(), data.end());
  test::writeBytes(path, out);
}

double maxAbsDiff(const semantics::RowMatrixXf& actual, const nlohmann::json& expected) {
  double worst = 0;
  EXPECT_EQ(actual.rows(), static_cast<Eigen::Index>(expected.size()));
  for (Eigen::Index r = 0; r < actual.rows() && r < static_cast<Eigen::Index>(expected.size());
       ++r) {
    EXPECT_EQ(actual.cols(), static_cast<Eigen::Index>(expected[r].size()));
    for (Eigen::Index c = 0; c < actual.cols(); ++c) {
      worst = std::max(worst, std::abs(actual(r, c) - expected[r][c].get<double>()));
    }
  }
  return worst;
}

TEST(BertEncoder, TokenizerMatchesTheHandWrittenIdsOfTheFixture) {
  const semantics::BertEncoder bert = semantics::BertEncoder::loadDirectory(kTinyBert);
  for (const auto& c : expectedCases()) {
    const std::string phrase = c["phrase"];
    EXPECT_EQ(bert.tokenizer().encode(phrase), c["ids"].get<std::vector<int>>()) << phrase;
    std::vector<std::string> tokens = bert.tokenizer().tokenize(phrase);
    EXPECT_EQ(tokens, c["tokens"].get<std::vector<std::string>>()) << phrase;
  }
}

TEST(BertEncoder, ForwardPassEqualsPyTorchReference) {
  const semantics::BertEncoder bert = semantics::BertEncoder::loadDirectory(kTinyBert);
  EXPECT_EQ(bert.dimension(), 32);
  EXPECT_EQ(bert.config().num_hidden_layers, 2);
  for (const auto& c : expectedCases()) {
    const semantics::RowMatrixXf hidden = bert.forward(c["ids"].get<std::vector<int>>());
    EXPECT_LT(maxAbsDiff(hidden, c["last_hidden"]), 1e-4) << c["phrase"];
  }
  // Pooling = mean over all tokens including [CLS] and [SEP].
  const auto c = expectedCases()[0];
  const Eigen::VectorXf pooled = bert.embed(c["phrase"].get<std::string>());
  ASSERT_EQ(pooled.size(), 32);
  for (int i = 0; i < 32; ++i) EXPECT_NEAR(pooled[i], c["pooled"][i].get<double>(), 1e-4);
  // Deterministic.
  EXPECT_EQ(bert.embed("dog"), bert.embed("dog"));
}

TEST(BertEncoder, ForwardPassIsSensitiveToEveryToken) {
  // Guards against a reference test that passes trivially (e.g. only the first row compared).
  const semantics::BertEncoder bert = semantics::BertEncoder::loadDirectory(kTinyBert);
  const auto c = expectedCases()[0];
  std::vector<int> ids = c["ids"].get<std::vector<int>>();
  ids[2] = bert.tokenizer().id("dog");
  EXPECT_GT(maxAbsDiff(bert.forward(ids), c["last_hidden"]), 1e-2);
}

TEST(BertEncoder, AcceptsUnprefixedNamesGammaBetaAndBf16) {
  const std::string dir = copyOfTinyBert("variants");
  rewriteSafetensors(
      dir + "/model.safetensors",
      [](const std::string& name) {
        std::string out = name.rfind("bert.", 0) == 0 ? name.substr(5) : name;
        const auto norm = out.find("LayerNorm.");
        if (norm != std::string::npos) {
          if (out.ends_with(".weight")) out = out.substr(0, out.size() - 7) + ".gamma";
          if (out.ends_with(".bias")) out = out.substr(0, out.size() - 5) + ".beta";
        }
        return out;
      },
      false);
  const semantics::BertEncoder renamed = semantics::BertEncoder::loadDirectory(dir);
  const auto c = expectedCases()[0];
  EXPECT_LT(maxAbsDiff(renamed.forward(c["ids"].get<std::vector<int>>()), c["last_hidden"]), 1e-4);

  rewriteSafetensors(
      dir + "/model.safetensors", [](const std::string& n) { return n; }, true);
  const semantics::BertEncoder bf16 = semantics::BertEncoder::loadDirectory(dir);
  // BF16 keeps 8 mantissa bits: close to, but not equal to, the F32 reference.
  const double diff = maxAbsDiff(bf16.forward(c["ids"].get<std::vector<int>>()), c["last_hidden"]);
  EXPECT_GT(diff, 1e-5);
  EXPECT_LT(diff, 0.5);
}

TEST(BertEncoder, BadModelDirectoriesGiveClearErrors) {
  EXPECT_THAT(errorOf([] { semantics::BertEncoder::loadDirectory("/nonexistent/bert"); }),
              HasSubstr("/nonexistent/bert: BERT model directory does not exist"));
  {
    const std::string dir = copyOfTinyBert("missing");
    fs::remove(dir + "/vocab.txt");
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("vocab.txt: missing file"));
  }
  {
    const std::string dir = copyOfTinyBert("truncated");
    auto bytes = test::readBytes(dir + "/model.safetensors");
    bytes.resize(bytes.size() / 2);
    test::writeBytes(dir + "/model.safetensors", bytes);
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("outside the data section"));
    bytes.resize(5);
    test::writeBytes(dir + "/model.safetensors", bytes);
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("not a safetensors file"));
  }
  {
    const std::string dir = copyOfTinyBert("novocab");
    test::writeText(dir + "/vocab.txt", "[PAD]\n[UNK]\n[SEP]\nhuman\n");
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }), HasSubstr("[CLS]"));
  }
  {
    const std::string dir = copyOfTinyBert("shape");
    std::ifstream in(dir + "/config.json");
    auto config = nlohmann::json::parse(in);
    in.close();
    config["intermediate_size"] = 48;
    test::writeText(dir + "/config.json", config.dump());
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("tensor bert.encoder.layer.0.intermediate.dense.weight: shape [64, 32], "
                          "expected [48, 32]"));
    config["intermediate_size"] = 64;
    config["num_attention_heads"] = 5;
    test::writeText(dir + "/config.json", config.dump());
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("num_attention_heads = 5"));
    config["num_attention_heads"] = 4;
    config["num_hidden_layers"] = 3;
    test::writeText(dir + "/config.json", config.dump());
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("tensor bert.encoder.layer.2.attention.self.query.weight is missing"));
    config.erase("num_hidden_layers");
    test::writeText(dir + "/config.json", config.dump());
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("config.json: required key 'num_hidden_layers' is missing"));
    config["num_hidden_layers"] = 2;
    config["hidden_act"] = "swish";
    test::writeText(dir + "/config.json", config.dump());
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("hidden_act = 'swish'"));
    test::writeText(dir + "/config.json", "{\"hidden_size\": ");
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("config.json: not valid JSON"));
  }
  {
    // A vocabulary larger than the embedding table does not fit the model.
    const std::string dir = copyOfTinyBert("bigvocab");
    std::ifstream in(dir + "/vocab.txt");
    std::string vocab((std::istreambuf_iterator<char>(in)), {});
    in.close();
    test::writeText(dir + "/vocab.txt", vocab + "extra\n");
    EXPECT_THAT(errorOf([&] { semantics::BertEncoder::loadDirectory(dir); }),
                HasSubstr("do not match"));
  }
}

TEST(BertEncoder, BadPhrasesAndIds) {
  const semantics::BertEncoder bert = semantics::BertEncoder::loadDirectory(kTinyBert);
  EXPECT_THAT(errorOf([&] { bert.embed(""); }), HasSubstr("has no tokens"));
  EXPECT_THAT(errorOf([&] { bert.embed("  "); }), HasSubstr("has no tokens"));
  EXPECT_THAT(errorOf([&] { bert.embed("zebra xylophone"); }), HasSubstr("all [UNK]"));
  EXPECT_EQ(errorOf([&] { bert.embed("zebra dog"); }), "<no error>");
  EXPECT_THAT(errorOf([&] { bert.forward({2, 999, 3}); }), HasSubstr("token id 999"));
  EXPECT_THAT(errorOf([&] { bert.forward(std::vector<int>(25, 13)); }),
              HasSubstr("25 tokens exceed max_position_embeddings = 24"));
}

TEST(BertEncoder, RandomWeightsHaveTheConfiguredShapes) {
  semantics::BertConfig config;
  config.vocab_size = 40;
  config.hidden_size = 16;
  config.num_hidden_layers = 1;
  config.num_attention_heads = 2;
  config.intermediate_size = 24;
  config.max_position_embeddings = 8;
  const semantics::BertWeights a = semantics::BertWeights::random(config, 7);
  const semantics::BertWeights b = semantics::BertWeights::random(config, 7);
  EXPECT_EQ(a.word_embeddings, b.word_embeddings);
  std::vector<std::string> vocab = {"[PAD]", "[UNK]", "[CLS]", "[SEP]", "dog"};
  const semantics::BertEncoder bert(config, a, semantics::WordPieceTokenizer(vocab), "random");
  EXPECT_EQ(bert.embed("dog").size(), 16);
  semantics::BertWeights broken = a;
  broken.layers[0].output_w.resize(16, 23);
  EXPECT_THAT(errorOf([&] {
                semantics::BertEncoder(config, broken, semantics::WordPieceTokenizer(vocab));
              }),
              HasSubstr("BertWeights.output_w: shape [16, 23], expected [16, 24]"));
}

}  // namespace
}  // namespace stem

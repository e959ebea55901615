#include "stem/semantics/bert_encoder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "stem/core/error.h"
#include "stem/core/random.h"
#include "stem/semantics/safetensors.h"

namespace stem::semantics {

namespace {

enum class Activation { kGeluErf, kGeluTanh, kRelu };

Activation activationOf(const std::string& name) {
  if (name == "gelu") return Activation::kGeluErf;
  if (name == "gelu_new" || name == "gelu_pytorch_tanh") return Activation::kGeluTanh;
  if (name == "relu") return Activation::kRelu;
  fail("BertConfig.hidden_act = '", name,
       "': not supported (accepted: gelu, gelu_new, gelu_pytorch_tanh, relu)");
}

void applyActivation(RowMatrixXf& x, Activation activation) {
  float* p = x.data();
  const Eigen::Index n = x.size();
  switch (activation) {
    case Activation::kGeluErf:
      for (Eigen::Index i = 0; i < n; ++i) {
        p[i] = 0.5f * p[i] * (1.0f + std::erf(p[i] * 0.70710678118654752f));
      }
      break;
    case Activation::kGeluTanh:
      for (Eigen::Index i = 0; i < n; ++i) {
        const float v = p[i];
        p[i] = 0.5f * v * (1.0f + std::tanh(0.7978845608028654f * (v + 0.044715f * v * v * v)));
      }
      break;
    case Activation::kRelu:
      for (Eigen::Index i = 0; i < n; ++i) p[i] = std::max(p[i], 0.0f);
      break;
  }
}

// Row-wise layer norm in place.
void layerNorm(RowMatrixXf& x, const Eigen::VectorXf& gamma, const Eigen::VectorXf& beta,
               double eps) {
  const Eigen::Index cols = x.cols();
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    auto row = x.row(r);
    const double mean = row.cast<double>().mean();
    const double var =
        (row.cast<double>().array() - mean).square().sum() / static_cast<double>(cols);
    const float inv = static_cast<float>(1.0 / std::sqrt(var + eps));
    const float m = static_cast<float>(mean);
    row = ((row.array() - m) * inv * gamma.transpose().array() + beta.transpose().array()).matrix();
  }
}

// y = x W^T + b.
RowMatrixXf dense(const RowMatrixXf& x, const RowMatrixXf& w, const Eigen::VectorXf& b) {
  RowMatrixXf y = x * w.transpose();
  y.rowwise() += b.transpose();
  return y;
}

int jsonInt(const nlohmann::json& json, const std::string& key, const std::string& path,
            int fallback, bool required) {
  if (!json.contains(key)) {
    if (required) fail(path, ": required key '", key, "' is missing");
    return fallback;
  }
  const auto& value = json[key];
  if (!value.is_number_integer()) fail(path, ": key '", key, "' must be an integer");
  const auto v = value.get<std::int64_t>();
  if (v < 0 || v > (1 << 30)) fail(path, ": key '", key, "' = ", v, " out of range");
  return static_cast<int>(v);
}

class WeightReader {
 public:
  explicit WeightReader(const SafetensorsFile& file) : file_(file) {
    prefix_ = file.has("bert.embeddings.word_embeddings.weight") ? "bert." : "";
  }

  RowMatrixXf matrix(const std::string& name, int rows, int cols) const {
    FloatTensor t = file_.tensor(prefix_ + name, {rows, cols});
    RowMatrixXf m(rows, cols);
    std::copy(t.values.begin(), t.values.end(), m.data());
    return m;
  }
  Eigen::VectorXf vector(const std::string& name, int size) const {
    FloatTensor t = file_.tensor(prefix_ + name, {size});
    Eigen::VectorXf v(size);
    std::copy(t.values.begin(), t.values.end(), v.data());
    return v;
  }
  // LayerNorm parameters are "weight"/"bias" in current checkpoints, "gamma"/"beta" in old ones.
  void norm(const std::string& base, int size, Eigen::VectorXf& gamma,
            Eigen::VectorXf& beta) const {
    const bool old = !file_.has(prefix_ + base + ".weight") && file_.has(prefix_ + base + ".gamma");
    gamma = vector(base + (old ? ".gamma" : ".weight"), size);
    beta = vector(base + (old ? ".beta" : ".bias"), size);
  }

 private:
  const SafetensorsFile& file_;
  std::string prefix_;
};

void checkMatrix(const RowMatrixXf& m, Eigen::Index rows, Eigen::Index cols, const char* name) {
  if (m.rows() != rows || m.cols() != cols) {
    fail("BertWeights.", name, ": shape [", m.rows(), ", ", m.cols(), "], expected [", rows, ", ",
         cols, "]");
  }
}

void checkVector(const Eigen::VectorXf& v, Eigen::Index size, const char* name) {
  if (v.size() != size) fail("BertWeights.", name, ": size ", v.size(), ", expected ", size);
}

}  // namespace

void BertConfig::validate() const {
  checkField(vocab_size > 0, "BertConfig", "vocab_size", vocab_size, "must be > 0");
  checkField(hidden_size > 0, "BertConfig", "hidden_size", hidden_size, "must be > 0");
  checkField(num_hidden_layers >= 0, "BertConfig", "num_hidden_layers", num_hidden_layers,
             "must be >= 0");
  checkField(num_attention_heads > 0 && hidden_size % std::max(num_attention_heads, 1) == 0,
             "BertConfig", "num_attention_heads", num_attention_heads,
             "must be > 0 and divide hidden_size = " + std::to_string(hidden_size));
  checkField(intermediate_size > 0, "BertConfig", "intermediate_size", intermediate_size,
             "must be > 0");
  checkField(max_position_embeddings >= 2, "BertConfig", "max_position_embeddings",
             max_position_embeddings, "must be >= 2 ([CLS] and [SEP])");
  checkField(type_vocab_size >= 1, "BertConfig", "type_vocab_size", type_vocab_size,
             "must be >= 1");
  checkField(layer_norm_eps > 0 && layer_norm_eps < 1, "BertConfig", "layer_norm_eps",
             layer_norm_eps, "must be in (0, 1)");
  activationOf(hidden_act);
}

BertConfig BertConfig::loadJson(const std::string& path) {
  std::ifstream file(path);
  if (!file) fail(path, ": cannot open BERT config file");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& e) {
    fail(path, ": not valid JSON: ", e.what());
  }
  if (!json.is_object()) fail(path, ": must be a JSON object");
  BertConfig c;
  c.vocab_size = jsonInt(json, "vocab_size", path, c.vocab_size, true);
  c.hidden_size = jsonInt(json, "hidden_size", path, c.hidden_size, true);
  c.num_hidden_layers = jsonInt(json, "num_hidden_layers", path, c.num_hidden_layers, true);
  c.num_attention_heads = jsonInt(json, "num_attention_heads", path, c.num_attention_heads, true);
  c.intermediate_size = jsonInt(json, "intermediate_size", path, c.intermediate_size, true);
  c.max_position_embeddings =
      jsonInt(json, "max_position_embeddings", path, c.max_position_embeddings, true);
  c.type_vocab_size = jsonInt(json, "type_vocab_size", path, c.type_vocab_size, false);
  if (json.contains("layer_norm_eps")) {
    if (!json["layer_norm_eps"].is_number()) fail(path, ": key 'layer_norm_eps' must be a number");
    c.layer_norm_eps = json["layer_norm_eps"].get<double>();
  }
  if (json.contains("hidden_act")) {
    if (!json["hidden_act"].is_string()) fail(path, ": key 'hidden_act' must be a string");
    c.hidden_act = json["hidden_act"].get<std::string>();
  }
  if (json.contains("position_embedding_type") &&
      json["position_embedding_type"] != nlohmann::json("absolute")) {
    fail(path, ": position_embedding_type ", json["position_embedding_type"].dump(),
         " is not supported (accepted: \"absolute\")");
  }
  try {
    c.validate();
  } catch (const Error& e) {
    fail(path, ": ", e.what());
  }
  return c;
}

BertConfig BertConfig::base() { return BertConfig{}; }

BertConfig BertConfig::large() {
  BertConfig c;
  c.hidden_size = 1024;
  c.num_hidden_layers = 24;
  c.num_attention_heads = 16;
  c.intermediate_size = 4096;
  return c;
}

BertWeights BertWeights::loadSafetensors(const std::string& path, const BertConfig& config) {
  config.validate();
  const SafetensorsFile file = SafetensorsFile::load(path);
  const WeightReader r(file);
  const int h = config.hidden_size;
  const int inter = config.intermediate_size;
  BertWeights w;
  w.word_embeddings = r.matrix("embeddings.word_embeddings.weight", config.vocab_size, h);
  w.position_embeddings =
      r.matrix("embeddings.position_embeddings.weight", config.max_position_embeddings, h);
  w.token_type_embeddings =
      r.matrix("embeddings.token_type_embeddings.weight", config.type_vocab_size, h);
  r.norm("embeddings.LayerNorm", h, w.embedding_norm_gamma, w.embedding_norm_beta);
  for (int i = 0; i < config.num_hidden_layers; ++i) {
    const std::string p = "encoder.layer." + std::to_string(i) + ".";
    BertLayerWeights l;
    l.query_w = r.matrix(p + "attention.self.query.weight", h, h);
    l.query_b = r.vector(p + "attention.self.query.bias", h);
    l.key_w = r.matrix(p + "attention.self.key.weight", h, h);
    l.key_b = r.vector(p + "attention.self.key.bias", h);
    l.value_w = r.matrix(p + "attention.self.value.weight", h, h);
    l.value_b = r.vector(p + "attention.self.value.bias", h);
    l.attention_out_w = r.matrix(p + "attention.output.dense.weight", h, h);
    l.attention_out_b = r.vector(p + "attention.output.dense.bias", h);
    r.norm(p + "attention.output.LayerNorm", h, l.attention_norm_gamma, l.attention_norm_beta);
    l.intermediate_w = r.matrix(p + "intermediate.dense.weight", inter, h);
    l.intermediate_b = r.vector(p + "intermediate.dense.bias", inter);
    l.output_w = r.matrix(p + "output.dense.weight", h, inter);
    l.output_b = r.vector(p + "output.dense.bias", h);
    r.norm(p + "output.LayerNorm", h, l.output_norm_gamma, l.output_norm_beta);
    w.layers.push_back(std::move(l));
  }
  return w;
}

BertWeights BertWeights::random(const BertConfig& config, std::uint64_t seed) {
  config.validate();
  Random rng(seed);
  const auto mat = [&](int rows, int cols) {
    RowMatrixXf m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i)
      m.data()[i] = static_cast<float>(0.02 * rng.normal());
    return m;
  };
  const auto vec = [&](int size) {
    Eigen::VectorXf v(size);
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = static_cast<float>(0.02 * rng.normal());
    return v;
  };
  const int h = config.hidden_size;
  const int inter = config.intermediate_size;
  BertWeights w;
  w.word_embeddings = mat(config.vocab_size, h);
  w.position_embeddings = mat(config.max_position_embeddings, h);
  w.token_type_embeddings = mat(config.type_vocab_size, h);
  w.embedding_norm_gamma = Eigen::VectorXf::Ones(h);
  w.embedding_norm_beta = Eigen::VectorXf::Zero(h);
  for (int i = 0; i < config.num_hidden_layers; ++i) {
    BertLayerWeights l;
    l.query_w = mat(h, h);
    l.query_b = vec(h);
    l.key_w = mat(h, h);
    l.key_b = vec(h);
    l.value_w = mat(h, h);
    l.value_b = vec(h);
    l.attention_out_w = mat(h, h);
    l.attention_out_b = vec(h);
    l.attention_norm_gamma = Eigen::VectorXf::Ones(h);
    l.attention_norm_beta = Eigen::VectorXf::Zero(h);
    l.intermediate_w = mat(inter, h);
    l.intermediate_b = vec(inter);
    l.output_w = mat(h, inter);
    l.output_b = vec(h);
    l.output_norm_gamma = Eigen::VectorXf::Ones(h);
    l.output_norm_beta = Eigen::VectorXf::Zero(h);
    w.layers.push_back(std::move(l));
  }
  return w;
}

BertEncoder BertEncoder::loadDirectory(const std::string& directory) {
  namespace fs = std::filesystem;
  const fs::path dir(directory);
  if (!fs::is_directory(dir)) {
    fail(directory,
         ": BERT model directory does not exist (expected config.json, vocab.txt, "
         "model.safetensors)");
  }
  for (const char* name : {"config.json", "vocab.txt", "model.safetensors"}) {
    if (!fs::is_regular_file(dir / name)) {
      fail((dir / name).string(), ": missing file of the BERT model directory");
    }
  }
  BertConfig config = BertConfig::loadJson((dir / "config.json").string());
  WordPieceTokenizer tokenizer = WordPieceTokenizer::loadVocab((dir / "vocab.txt").string());
  BertWeights weights = BertWeights::loadSafetensors((dir / "model.safetensors").string(), config);
  const std::string name = "bert (" + dir.filename().string() + ")";
  return BertEncoder(std::move(config), std::move(weights), std::move(tokenizer), name);
}

BertEncoder::BertEncoder(BertConfig config, BertWeights weights, WordPieceTokenizer tokenizer,
                         std::string name)
    : config_(std::move(config)),
      weights_(std::move(weights)),
      tokenizer_(std::move(tokenizer)),
      name_(std::move(name)) {
  config_.validate();
  const int h = config_.hidden_size;
  const int inter = config_.intermediate_size;
  const BertWeights& w = weights_;
  checkMatrix(w.word_embeddings, config_.vocab_size, h, "word_embeddings");
  checkMatrix(w.position_embeddings, config_.max_position_embeddings, h, "position_embeddings");
  checkMatrix(w.token_type_embeddings, config_.type_vocab_size, h, "token_type_embeddings");
  checkVector(w.embedding_norm_gamma, h, "embedding_norm_gamma");
  checkVector(w.embedding_norm_beta, h, "embedding_norm_beta");
  if (static_cast<int>(w.layers.size()) != config_.num_hidden_layers) {
    fail("BertWeights.layers: ", w.layers.size(), " layers, expected ", config_.num_hidden_layers);
  }
  for (const auto& l : w.layers) {
    checkMatrix(l.query_w, h, h, "query_w");
    checkMatrix(l.key_w, h, h, "key_w");
    checkMatrix(l.value_w, h, h, "value_w");
    checkMatrix(l.attention_out_w, h, h, "attention_out_w");
    checkMatrix(l.intermediate_w, inter, h, "intermediate_w");
    checkMatrix(l.output_w, h, inter, "output_w");
    checkVector(l.query_b, h, "query_b");
    checkVector(l.key_b, h, "key_b");
    checkVector(l.value_b, h, "value_b");
    checkVector(l.attention_out_b, h, "attention_out_b");
    checkVector(l.attention_norm_gamma, h, "attention_norm_gamma");
    checkVector(l.attention_norm_beta, h, "attention_norm_beta");
    checkVector(l.intermediate_b, inter, "intermediate_b");
    checkVector(l.output_b, h, "output_b");
    checkVector(l.output_norm_gamma, h, "output_norm_gamma");
    checkVector(l.output_norm_beta, h, "output_norm_beta");
  }
  if (tokenizer_.vocabSize() > static_cast<std::size_t>(config_.vocab_size)) {
    fail("BertEncoder: vocabulary has ", tokenizer_.vocabSize(), " tokens but the model only ",
         config_.vocab_size, " embeddings (vocab.txt and model do not match)");
  }
}

RowMatrixXf BertEncoder::forward(const std::vector<int>& ids) const {
  const int n = static_cast<int>(ids.size());
  if (n == 0) fail("BertEncoder: no tokens");
  if (n > config_.max_position_embeddings) {
    fail("BertEncoder: ", n,
         " tokens exceed max_position_embeddings = ", config_.max_position_embeddings);
  }
  const int h = config_.hidden_size;
  const BertWeights& w = weights_;
  RowMatrixXf x(n, h);
  for (int t = 0; t < n; ++t) {
    if (ids[t] < 0 || ids[t] >= config_.vocab_size) {
      fail("BertEncoder: token id ", ids[t], " outside [0, ", config_.vocab_size, ")");
    }
    x.row(t) = w.word_embeddings.row(ids[t]) + w.position_embeddings.row(t) +
               w.token_type_embeddings.row(0);
  }
  const double eps = config_.layer_norm_eps;
  layerNorm(x, w.embedding_norm_gamma, w.embedding_norm_beta, eps);

  const int heads = config_.num_attention_heads;
  const int d = h / heads;
  const float scale = 1.0f / std::sqrt(static_cast<float>(d));
  const Activation activation = activationOf(config_.hidden_act);
  RowMatrixXf context(n, h);
  for (const auto& l : w.layers) {
    const RowMatrixXf q = dense(x, l.query_w, l.query_b);
    const RowMatrixXf k = dense(x, l.key_w, l.key_b);
    const RowMatrixXf v = dense(x, l.value_w, l.value_b);
    for (int head = 0; head < heads; ++head) {
      const auto qh = q.middleCols(head * d, d);
      const auto kh = k.middleCols(head * d, d);
      const auto vh = v.middleCols(head * d, d);
      RowMatrixXf scores = (qh * kh.transpose()) * scale;
      for (int r = 0; r < n; ++r) {
        auto row = scores.row(r);
        const float m = row.maxCoeff();
        row = (row.array() - m).exp().matrix();
        row /= row.sum();
      }
      context.middleCols(head * d, d).noalias() = scores * vh;
    }
    RowMatrixXf attention = dense(context, l.attention_out_w, l.attention_out_b);
    attention += x;
    layerNorm(attention, l.attention_norm_gamma, l.attention_norm_beta, eps);
    RowMatrixXf hidden = dense(attention, l.intermediate_w, l.intermediate_b);
    applyActivation(hidden, activation);
    x = dense(hidden, l.output_w, l.output_b);
    x += attention;
    layerNorm(x, l.output_norm_gamma, l.output_norm_beta, eps);
  }
  return x;
}

Eigen::VectorXf BertEncoder::embed(std::string_view phrase) const {
  const std::vector<int> ids = tokenizer_.encode(phrase);
  if (ids.size() <= 2) fail("BertEncoder: phrase '", phrase, "' has no tokens");
  const bool all_unknown =
      std::all_of(ids.begin() + 1, ids.end() - 1, [&](int id) { return id == tokenizer_.unkId(); });
  if (all_unknown) {
    fail("BertEncoder: phrase '", phrase, "' has no word known to the vocabulary (all [UNK])");
  }
  const RowMatrixXf hidden = forward(ids);
  return hidden.colwise().mean().transpose();
}

}  // namespace stem::semantics

#pragma once
// BERT text encoder (the model the original implementation used for its priority tables,
// bert-large-uncased). A model directory holds the files of a Hugging Face BERT checkpoint:
//   config.json        hidden_size, num_hidden_layers, num_attention_heads, intermediate_size,
//                      vocab_size, max_position_embeddings, type_vocab_size, layer_norm_eps,
//                      hidden_act (other keys are ignored: the file is written by third parties)
//   vocab.txt          WordPiece vocabulary (see wordpiece.h)
//   model.safetensors  weights, names with or without the "bert." prefix, LayerNorm parameters
//                      named weight/bias or gamma/beta; F32, F16 or BF16
// Forward pass (float32, Eigen, single thread): token + position + token-type-0 embeddings, layer
// norm; per layer: multi-head self-attention (softmax(Q K^T / sqrt(d_head)) V), output projection,
// residual + layer norm, feed-forward dense -> activation -> dense, residual + layer norm.
// Pooling: mean of the last hidden state over all tokens, [CLS] and [SEP] included (as the
// original implementation does).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "stem/semantics/text_encoder.h"
#include "stem/semantics/wordpiece.h"

namespace stem::semantics {

struct BertConfig {
  int vocab_size = 30522;
  int hidden_size = 768;
  int num_hidden_layers = 12;
  int num_attention_heads = 12;
  int intermediate_size = 3072;
  int max_position_embeddings = 512;
  int type_vocab_size = 2;
  double layer_norm_eps = 1e-12;
  /// "gelu" (erf form), "gelu_new" / "gelu_pytorch_tanh" (tanh approximation) or "relu".
  std::string hidden_act = "gelu";

  /// Throws stem::Error naming BertConfig.<field> (positive sizes, hidden divisible by heads).
  void validate() const;
  /// Reads a Hugging Face config.json; throws naming the file and key.
  static BertConfig loadJson(const std::string& path);
  /// bert-base-uncased and bert-large-uncased shapes.
  static BertConfig base();
  static BertConfig large();
};

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Weights in PyTorch layout: a dense layer's weight is [out, in], y = x W^T + b.
struct BertLayerWeights {
  RowMatrixXf query_w, key_w, value_w, attention_out_w;  // [hidden, hidden]
  Eigen::VectorXf query_b, key_b, value_b, attention_out_b;
  Eigen::VectorXf attention_norm_gamma, attention_norm_beta;
  RowMatrixXf intermediate_w;  // [intermediate, hidden]
  Eigen::VectorXf intermediate_b;
  RowMatrixXf output_w;  // [hidden, intermediate]
  Eigen::VectorXf output_b;
  Eigen::VectorXf output_norm_gamma, output_norm_beta;
};

struct BertWeights {
  RowMatrixXf word_embeddings;        // [vocab_size, hidden]
  RowMatrixXf position_embeddings;    // [max_position_embeddings, hidden]
  RowMatrixXf token_type_embeddings;  // [type_vocab_size, hidden]
  Eigen::VectorXf embedding_norm_gamma, embedding_norm_beta;
  std::vector<BertLayerWeights> layers;

  /// Reads and shape-checks every tensor against `config`; throws naming the file and tensor.
  static BertWeights loadSafetensors(const std::string& path, const BertConfig& config);
  /// Deterministic random weights of the given shapes (benchmarks; normal(0, 0.02) like BERT's
  /// initialisation, layer norms gamma 1 / beta 0).
  static BertWeights random(const BertConfig& config, std::uint64_t seed);
};

class BertEncoder : public TextEncoder {
 public:
  /// Loads config.json, vocab.txt and model.safetensors from `directory`; throws stem::Error
  /// naming the missing or malformed file.
  static BertEncoder loadDirectory(const std::string& directory);
  /// Checks that the weights have the config's shapes and the vocabulary fits the embeddings.
  BertEncoder(BertConfig config, BertWeights weights, WordPieceTokenizer tokenizer,
              std::string name = "bert");

  std::string name() const override { return name_; }
  int dimension() const override { return config_.hidden_size; }
  /// Mean-pooled last hidden state of [CLS] phrase [SEP].
  Eigen::VectorXf embed(std::string_view phrase) const override;

  /// Last hidden state [tokens, hidden] for token ids (each < vocab_size, at most
  /// max_position_embeddings of them); throws stem::Error otherwise.
  RowMatrixXf forward(const std::vector<int>& ids) const;

  const BertConfig& config() const { return config_; }
  const WordPieceTokenizer& tokenizer() const { return tokenizer_; }

 private:
  BertConfig config_;
  BertWeights weights_;
  WordPieceTokenizer tokenizer_;
  std::string name_;
};

}  // namespace stem::semantics

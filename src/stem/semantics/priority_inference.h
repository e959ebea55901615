#pragma once
// Offline priority inference (paper, "Offline Priority Inference"; stem_original.md section 6.2):
//   phrase   = "<target> <context>", e.g. "human" + "in earthquake" -> "human in earthquake"
//   s_k      = cos(embed(phrase), embed(label_k))          for every non-target label k
//   p_k      = 1 + (p_max - 1) (s_k - min s) / (max s - min s), rounded half to even
//              (numpy's round, as the original implementation)
//   p_target = p_max
// Ties: labels with equal s_k get equal p_k. When max s == min s (one non-target label, or all
// scores equal) the scale carries no information and every non-target label gets 1.
// Label names are embedded with '_' read as a space ("fire_extinguisher" -> "fire extinguisher").

#include <string>
#include <vector>

#include "stem/core/labels.h"
#include "stem/semantics/priority_table.h"
#include "stem/semantics/text_encoder.h"

namespace stem::semantics {

struct PriorityInferenceConfig {
  std::string target = "human";  ///< a label of the label set
  std::string context;           ///< appended to the target, e.g. "in earthquake"; may be empty
  int p_max = PriorityTable::kDefaultPMax;  ///< >= 2

  /// Throws stem::Error naming PriorityInferenceConfig.<field>.
  void validate() const;
  /// "<target> <context>" (trimmed).
  std::string phrase() const;
};

struct PriorityInferenceResult {
  PriorityTable table;
  std::string phrase;                ///< the contextual target phrase that was embedded
  std::vector<double> similarities;  ///< per label (label-set order); NaN for the target
};

/// Integer priorities from scores by the min-max formula above (inputs must be finite).
std::vector<int> scaleToPriorities(const std::vector<double>& scores, int p_max);

/// Cosine similarity; 0 when either vector is zero.
double cosineSimilarity(const Eigen::VectorXf& a, const Eigen::VectorXf& b);

/// Runs the inference. Throws stem::Error for an invalid config, a target that is not a label, a
/// label set without non-target labels, or a label / phrase the encoder cannot embed (naming it).
PriorityInferenceResult inferPriorities(const TextEncoder& encoder, const LabelSet& labels,
                                        const PriorityInferenceConfig& config);

/// Spearman rank correlation of two equally long sequences (average ranks for ties); NaN when
/// either sequence is constant.
double spearmanCorrelation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace stem::semantics

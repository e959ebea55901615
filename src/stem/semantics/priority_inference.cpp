#include "stem/semantics/priority_inference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "stem/core/error.h"

namespace stem::semantics {

namespace {

std::string trimmed(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::vector<double> averageRanks(const std::vector<double>& values) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size());
  std::size_t i = 0;
  while (i < order.size()) {
    std::size_t j = i;
    while (j + 1 < order.size() && values[order[j + 1]] == values[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) ranks[order[k]] = rank;
    i = j + 1;
  }
  return ranks;
}

}  // namespace

void PriorityInferenceConfig::validate() const {
  checkField(!trimmed(target).empty(), "PriorityInferenceConfig", "target", "''",
             "must name a label");
  checkField(p_max >= 2 && p_max <= PriorityTable::kMaxPMax, "PriorityInferenceConfig", "p_max",
             p_max, "must be an integer in [2, 255]");
}

std::string PriorityInferenceConfig::phrase() const {
  return trimmed(trimmed(target) + " " + trimmed(context));
}

std::vector<int> scaleToPriorities(const std::vector<double>& scores, int p_max) {
  if (p_max < 2) fail("scaleToPriorities: p_max = ", p_max, ": must be >= 2");
  std::vector<int> out(scores.size(), 1);
  if (scores.empty()) return out;
  for (double s : scores) {
    if (!std::isfinite(s)) fail("scaleToPriorities: score ", s, " is not finite");
  }
  const auto [lo, hi] = std::minmax_element(scores.begin(), scores.end());
  const double range = *hi - *lo;
  if (!(range > 0)) return out;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const double p = 1.0 + (p_max - 1) * (scores[i] - *lo) / range;
    // Round half to even, like numpy.round; clamp against rounding noise.
    const double r = p - std::floor(p) == 0.5 ? 2.0 * std::round(p / 2.0) : std::round(p);
    out[i] = std::clamp(static_cast<int>(r), 1, p_max);
  }
  return out;
}

double cosineSimilarity(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  STEM_ASSERT(a.size() == b.size(), "cosineSimilarity: vectors of different length");
  const Eigen::VectorXd x = a.cast<double>();
  const Eigen::VectorXd y = b.cast<double>();
  const double norms = x.norm() * y.norm();
  if (norms == 0) return 0;
  return x.dot(y) / norms;
}

PriorityInferenceResult inferPriorities(const TextEncoder& encoder, const LabelSet& labels,
                                        const PriorityInferenceConfig& config) {
  config.validate();
  const std::string target = trimmed(config.target);
  const auto target_index = labels.find(target);
  if (!target_index) {
    std::string names;
    for (const auto& n : labels.names()) names += (names.empty() ? "" : ", ") + n;
    fail("PriorityInferenceConfig.target = '", target, "': not a label (labels: ", names, ")");
  }
  if (labels.size() < 2) fail("priority inference: the label set has no label besides the target");
  const std::string phrase = config.phrase();
  const Eigen::VectorXf anchor = encoder.embed(phrase);
  std::vector<double> scores;
  std::vector<std::size_t> indices;
  std::vector<double> similarities(labels.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i == *target_index) continue;
    std::string text = labels.name(i);
    std::replace(text.begin(), text.end(), '_', ' ');
    Eigen::VectorXf embedding;
    try {
      embedding = encoder.embed(text);
    } catch (const Error& e) {
      fail("priority inference: label '", labels.name(i), "': ", e.what());
    }
    similarities[i] = cosineSimilarity(anchor, embedding);
    scores.push_back(similarities[i]);
    indices.push_back(i);
  }
  const std::vector<int> priorities = scaleToPriorities(scores, config.p_max);
  PriorityTable table(labels, target, config.p_max);
  for (std::size_t k = 0; k < indices.size(); ++k)
    table.set(labels.name(indices[k]), priorities[k]);
  return {std::move(table), phrase, std::move(similarities)};
}

double spearmanCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) fail("spearmanCorrelation: sequences of different length");
  if (a.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const auto ra = averageRanks(a);
  const auto rb = averageRanks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n;
  const double mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  if (saa == 0 || sbb == 0) return std::numeric_limits<double>::quiet_NaN();
  return sab / std::sqrt(saa * sbb);
}

}  // namespace stem::semantics

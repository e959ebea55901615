// `stem priorities`: offline priority inference (semantics/priority_inference.h). Embeds the
// contextual target phrase and every label with GloVe or BERT, scales the cosine similarities to
// integer priorities and prints / writes the semantics::PriorityTable YAML (usable by `stem run
// --priorities`).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>

#include "command.h"
#include "stem/core/error.h"
#include "stem/semantics/bert_encoder.h"
#include "stem/semantics/glove_encoder.h"
#include "stem/semantics/priority_inference.h"
#include "stem/semantics/priority_table.h"

namespace stem::app {
namespace {

struct PrioritiesOptions {
  std::string labels_file;
  std::string target = "human";
  std::string context;
  std::string encoder = "glove";
  std::string model;
  int p_max = semantics::PriorityTable::kDefaultPMax;
  std::string out;
  std::string compare;
};

std::unique_ptr<semantics::TextEncoder> makeEncoder(const PrioritiesOptions& o) {
  if (o.encoder == "bert") {
    if (o.model.empty()) {
      fail(
          "--model DIR is required with --encoder bert (a directory with config.json, vocab.txt "
          "and model.safetensors, e.g. bert-large-uncased)");
    }
    return std::make_unique<semantics::BertEncoder>(semantics::BertEncoder::loadDirectory(o.model));
  }
  if (o.encoder == "glove") {
    if (!o.model.empty()) {
      if (o.model.ends_with(".json"))
        return std::make_unique<semantics::GloveEncoder>(
            semantics::GloveEncoder::loadJson(o.model));
      return std::make_unique<semantics::GloveEncoder>(semantics::GloveEncoder::open(o.model));
    }
    bool converted = false;
    if (!std::filesystem::exists(semantics::GloveEncoder::defaultBinaryPath())) {
      std::cerr << "stem priorities: converting " << semantics::GloveEncoder::defaultJsonPath()
                << " once into " << semantics::GloveEncoder::defaultBinaryPath() << " ...\n";
    }
    auto glove = std::make_unique<semantics::GloveEncoder>(semantics::GloveEncoder::openCached(
        semantics::GloveEncoder::defaultJsonPath(), semantics::GloveEncoder::defaultBinaryPath(),
        &converted));
    return glove;
  }
  fail("--encoder '", o.encoder, "': accepted glove, bert");
}

int run(const PrioritiesOptions& o) {
  const LabelSet labels =
      o.labels_file.empty() ? LabelSet::defaults() : semantics::loadLabelFile(o.labels_file);
  semantics::PriorityInferenceConfig config;
  config.target = o.target;
  config.context = o.context;
  config.p_max = o.p_max;
  config.validate();
  const auto encoder = makeEncoder(o);
  const semantics::PriorityInferenceResult result =
      semantics::inferPriorities(*encoder, labels, config);
  const semantics::PriorityTable& table = result.table;

  std::cout << "encoder: " << encoder->name() << "\n";
  std::cout << "phrase:  \"" << result.phrase << "\"   p_max: " << table.pMax() << "\n";
  if (const auto* glove = dynamic_cast<const semantics::GloveEncoder*>(encoder.get())) {
    const auto words = glove->analyze(result.phrase);
    if (!words.unknown.empty()) {
      std::cout << "note: words without a vector in the phrase were skipped:";
      for (const auto& w : words.unknown) std::cout << " " << w;
      std::cout << "\n";
    }
  }

  std::vector<std::size_t> order(labels.size());
  std::iota(order.begin(), order.end(), 0u);
  const auto sim = [&](std::size_t i) {
    return std::isnan(result.similarities[i]) ? 2.0 : result.similarities[i];
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const int pa = table.priority(labels.name(a));
    const int pb = table.priority(labels.name(b));
    return pa != pb ? pa > pb : sim(a) > sim(b);
  });

  std::optional<semantics::PriorityTable> reference;
  if (!o.compare.empty()) {
    const auto names = semantics::PriorityTable::builtinNames();
    reference = std::find(names.begin(), names.end(), o.compare) != names.end()
                    ? semantics::PriorityTable::builtin(o.compare)
                    : semantics::PriorityTable::loadFile(o.compare, labels);
  }
  std::size_t width = 5;
  for (const auto& n : labels.names()) width = std::max(width, n.size());
  std::cout << "\n"
            << std::left << std::setw(static_cast<int>(width) + 2) << "label"
            << "priority  similarity";
  if (reference) std::cout << "  " << o.compare;
  std::cout << "\n";
  for (std::size_t i : order) {
    const std::string& name = labels.name(i);
    std::cout << std::left << std::setw(static_cast<int>(width) + 2) << name << std::right
              << std::setw(8) << table.priority(name) << "  ";
    if (std::isnan(result.similarities[i])) {
      std::cout << std::setw(10) << "(target)";
    } else {
      std::cout << std::setw(10) << std::fixed << std::setprecision(4) << result.similarities[i];
    }
    if (reference) {
      if (reference->labels().find(name)) {
        std::cout << std::setw(static_cast<int>(o.compare.size()) + 2) << reference->priority(name);
      }
    }
    std::cout << "\n";
  }
  if (reference) {
    // Rank correlation over the non-target labels the two tables share.
    std::vector<double> ours, theirs;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels.name(i) == table.target() || !reference->labels().find(labels.name(i))) continue;
      ours.push_back(result.similarities[i]);
      theirs.push_back(reference->priority(labels.name(i)));
    }
    std::vector<double> ours_p;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (labels.name(i) == table.target() || !reference->labels().find(labels.name(i))) continue;
      ours_p.push_back(table.priority(labels.name(i)));
    }
    std::cout << "\nSpearman rank correlation with " << o.compare << " over " << ours.size()
              << " labels: similarities " << std::setprecision(3)
              << semantics::spearmanCorrelation(ours, theirs) << ", priorities "
              << semantics::spearmanCorrelation(ours_p, theirs) << "\n";
  }

  if (!o.out.empty()) {
    std::vector<std::string> comments(labels.size());
    for (std::size_t i = 0; i < labels.size(); ++i) {
      std::ostringstream c;
      if (std::isnan(result.similarities[i])) {
        c << "target";
      } else {
        c << "similarity " << std::fixed << std::setprecision(4) << result.similarities[i];
      }
      comments[i] = c.str();
    }
    std::ofstream file(o.out);
    if (!file) fail(o.out, ": cannot write");
    file << "# Priority table inferred by `stem priorities`\n"
         << "# encoder: " << encoder->name() << "\n"
         << "# phrase: \"" << result.phrase << "\"\n"
         << table.toYaml(comments);
    if (!file) fail(o.out, ": cannot write");
    std::cout << "\nwrote " << o.out << "\n";
  }
  return 0;
}

const CommandRegistration registration{Command{
    "priorities",
    "Infer label priorities from a language model (GloVe or BERT) for a target phrase",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<PrioritiesOptions>();
      sub.add_option("--labels", o->labels_file,
                     "Label file, one label per line (default: the 23 built-in labels)");
      sub.add_option("--target", o->target, "Target label")->capture_default_str();
      sub.add_option("--context", o->context,
                     "Context appended to the target, e.g. \"in earthquake\"");
      sub.add_option("--encoder", o->encoder, "glove or bert")
          ->check(CLI::IsMember({"glove", "bert"}))
          ->capture_default_str();
      sub.add_option("--model", o->model,
                     "bert: model directory (config.json, vocab.txt, model.safetensors); glove: "
                     "package .json or converted .bin (default: the cache of install-deps.sh)");
      sub.add_option("--p-max", o->p_max, "Highest priority (>= 2)")->capture_default_str();
      sub.add_option("--out", o->out, "Write the PriorityTable YAML to this file");
      sub.add_option(
          "--compare", o->compare,
          "Compare with a built-in table (earthquake, cave, handcrafted) or a YAML file");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace stem::app

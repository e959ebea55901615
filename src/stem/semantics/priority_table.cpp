#include "stem/semantics/priority_table.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>

#include "stem/core/error.h"

namespace stem::semantics {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

// Priorities of the 22 non-target default labels (helmet ... plant), stem_original.md section 6.3.
using DefaultRow = std::array<int, 22>;
constexpr DefaultRow kEarthquake = {1, 8, 5, 5, 6, 5, 6, 5, 5, 7, 8,
                                    6, 4, 4, 7, 4, 1, 4, 2, 4, 5, 4};
constexpr DefaultRow kCave = {1, 8, 4, 4, 4, 4, 6, 4, 4, 6, 7, 6, 3, 3, 6, 3, 1, 3, 3, 3, 4, 4};
constexpr DefaultRow kHandcrafted = {1, 8, 5, 8, 4, 4, 6, 4, 4, 6, 7,
                                     6, 3, 3, 6, 3, 1, 3, 3, 3, 4, 4};

PriorityTable fromDefaultRow(const DefaultRow& row) {
  PriorityTable table(LabelSet::defaults(), "human", 8);
  const LabelSet& labels = table.labels();
  STEM_ASSERT(labels.size() == row.size() + 1, "default label set changed");
  for (std::size_t i = 0; i < row.size(); ++i) table.set(labels.name(i + 1), row[i]);
  return table;
}

std::string trim(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

}  // namespace

PriorityTable::PriorityTable(LabelSet labels, std::string target, int p_max, int default_priority)
    : labels_(std::move(labels)),
      target_(std::move(target)),
      p_max_(p_max),
      default_priority_(default_priority) {
  checkField(p_max_ >= 1 && p_max_ <= kMaxPMax, "PriorityTable", "p_max", p_max_,
             "must be an integer in [1, 255]");
  checkField(default_priority_ >= 1 && default_priority_ <= p_max_, "PriorityTable",
             "default_priority", default_priority_,
             "must be an integer in [1, p_max = " + std::to_string(p_max_) + "]");
  const auto value = labels_.value(target_);
  if (!value) {
    fail("PriorityTable.target = '", target_, "': not a label of the label set (",
         joined(labels_.names()), ")");
  }
  target_value_ = *value;
  lookup_.assign(labels_.size() + 1, static_cast<Priority>(default_priority_));
  lookup_[0] = 0;
  lookup_[target_value_] = static_cast<Priority>(p_max_);
}

PriorityTable PriorityTable::earthquake() { return fromDefaultRow(kEarthquake); }
PriorityTable PriorityTable::cave() { return fromDefaultRow(kCave); }
PriorityTable PriorityTable::handcrafted() { return fromDefaultRow(kHandcrafted); }

std::vector<std::string> PriorityTable::builtinNames() {
  return {"earthquake", "cave", "handcrafted"};
}

PriorityTable PriorityTable::builtin(std::string_view name) {
  if (name == "earthquake") return earthquake();
  if (name == "cave") return cave();
  if (name == "handcrafted") return handcrafted();
  fail("unknown built-in priority table '", name, "' (accepted: ", joined(builtinNames()), ")");
}

PriorityTable PriorityTable::forScene(std::string_view scene_name) {
  return scene_name.rfind("cave", 0) == 0 ? cave() : earthquake();
}

PriorityTable PriorityTable::fromNameOrFile(const std::string& name_or_file, const LabelSet& labels,
                                            std::string_view scene_name) {
  if (name_or_file.empty()) return forScene(scene_name);
  const auto names = builtinNames();
  if (std::find(names.begin(), names.end(), name_or_file) != names.end()) {
    return builtin(name_or_file);
  }
  return loadFile(name_or_file, labels);
}

PriorityTable PriorityTable::loadFile(const std::string& path, const LabelSet& labels) {
  ConfigNode root = ConfigNode::loadFile(path);
  return fromConfig(root, labels);
}

PriorityTable PriorityTable::loadString(const std::string& yaml, const std::string& source_name,
                                        const LabelSet& labels) {
  ConfigNode root = ConfigNode::loadString(yaml, source_name);
  return fromConfig(root, labels);
}

PriorityTable PriorityTable::fromConfig(ConfigNode& node, const LabelSet& labels) {
  int p_max = kDefaultPMax;
  node.read("p_max", p_max);
  if (p_max < 1 || p_max > kMaxPMax) {
    fail(node.where("p_max"), " = ", p_max, ": must be an integer in [1, 255]");
  }
  int default_priority = kDefaultUnknownPriority;
  node.read("default_priority", default_priority);
  if (default_priority < 1 || default_priority > p_max) {
    fail(node.where("default_priority"), " = ", default_priority, ": must be an integer in [1, ",
         p_max, "] (p_max)");
  }
  const auto target = node.require<std::string>("target");
  if (!labels.find(target)) {
    fail(node.where("target"), " = '", target, "': not a label of the label set (",
         joined(labels.names()), ")");
  }
  PriorityTable table(labels, target, p_max, default_priority);
  if (auto priorities = node.child("priorities")) {
    for (const auto& label : priorities->keys()) {
      if (!labels.find(label)) {
        fail(priorities->where(label), ": unknown label '", label,
             "' (labels: ", joined(labels.names()), ")");
      }
      const int priority = priorities->require<int>(label);
      if (priority < 1 || priority > p_max) {
        fail(priorities->where(label), " = ", priority, ": priority must be an integer in [1, ",
             p_max, "] (p_max)");
      }
      if (label == target && priority != p_max) {
        fail(priorities->where(label), " = ", priority, ": the target '", target,
             "' must have priority p_max = ", p_max);
      }
      table.set(label, priority);
    }
    priorities->finish();
  }
  node.finish();
  return table;
}

std::string PriorityTable::toYaml(const std::vector<std::string>& comments) const {
  std::ostringstream out;
  out << "p_max: " << p_max_ << "\n";
  out << "target: " << target_ << "\n";
  out << "default_priority: " << default_priority_ << "\n";
  out << "priorities:\n";
  std::size_t width = 0;
  for (const auto& name : labels_.names()) width = std::max(width, name.size());
  for (std::size_t i = 0; i < labels_.size(); ++i) {
    const std::string& name = labels_.name(i);
    std::string line = "  " + name + ": " + std::to_string(lookup_[i + 1]);
    if (i < comments.size() && !comments[i].empty()) {
      line.resize(std::max(line.size(), width + 8), ' ');
      line += "  # " + comments[i];
    }
    out << line << "\n";
  }
  return out.str();
}

void PriorityTable::set(std::string_view label, int priority) {
  const auto value = labels_.value(label);
  if (!value) {
    fail("PriorityTable: unknown label '", label, "' (labels: ", joined(labels_.names()), ")");
  }
  if (priority < 1 || priority > p_max_) {
    fail("PriorityTable: priority of '", label, "' = ", priority, ": must be an integer in [1, ",
         p_max_, "] (p_max)");
  }
  if (*value == target_value_ && priority != p_max_) {
    fail("PriorityTable: the target '", label, "' must have priority p_max = ", p_max_, ", not ",
         priority);
  }
  lookup_[*value] = static_cast<Priority>(priority);
}

int PriorityTable::priority(std::string_view label) const {
  const auto value = labels_.value(label);
  if (!value) {
    fail("PriorityTable: unknown label '", label, "' (labels: ", joined(labels_.names()), ")");
  }
  return lookup_[*value];
}

PriorityMask PriorityTable::mask(const LabelImage& labels) const {
  PriorityMask out;
  mask(labels, out);
  return out;
}

void PriorityTable::mask(const LabelImage& labels, PriorityMask& out) const {
  if (!out.sameShape(labels)) out = PriorityMask(labels.width(), labels.height());
  const std::uint16_t* in = labels.data();
  Priority* dst = out.data();
  const std::size_t n = labels.size();
  for (std::size_t i = 0; i < n; ++i) dst[i] = priorityOfValue(in[i]);
}

LabelSet loadLabelFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) fail(path, ": cannot open label file");
  std::vector<std::string> names;
  std::string line;
  int line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    const std::string name = trim(line);
    if (name.empty() || name.front() == '#') continue;
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      fail(path, ":", line_number, ": duplicate label '", name, "'");
    }
    names.push_back(name);
  }
  if (names.empty()) fail(path, ": label file lists no labels");
  return LabelSet(std::move(names));
}

}  // namespace stem::semantics

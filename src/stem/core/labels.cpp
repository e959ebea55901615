#include "stem/core/labels.h"

#include "stem/core/error.h"

namespace stem {

LabelSet LabelSet::defaults() {
  return LabelSet({"human", "helmet", "blood",  "chair",      "table",  "gun",    "drill", "phone",
                   "rubble", "flashlight", "radio", "dog", "worker", "knife", "wall",
                   "ground", "toy", "ball", "rope", "headphones", "sofa", "carpet", "plant"});
}

LabelSet::LabelSet(std::vector<std::string> names) {
  for (auto& name : names) {
    if (name.empty()) fail("LabelSet: empty label name at position ", names_.size());
    if (find(name)) fail("LabelSet: duplicate label '", name, "'");
    names_.push_back(std::move(name));
  }
  if (names_.size() >= 65535) fail("LabelSet: too many labels (", names_.size(), ", max 65534)");
}

std::optional<std::size_t> LabelSet::find(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return i;
  }
  return std::nullopt;
}

std::optional<SegmentationValue> LabelSet::value(std::string_view name) const {
  if (auto index = find(name)) return static_cast<SegmentationValue>(*index + 1);
  return std::nullopt;
}

std::optional<std::string> LabelSet::nameOfValue(SegmentationValue value) const {
  if (value == kBackground || value > names_.size()) return std::nullopt;
  return names_[value - 1];
}

std::size_t LabelSet::add(std::string name) {
  if (auto index = find(name)) return *index;
  if (name.empty()) fail("LabelSet: empty label name");
  names_.push_back(std::move(name));
  return names_.size() - 1;
}

}  // namespace stem

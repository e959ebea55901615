#pragma once
// The semantic label set. The default set is the 23 labels of the original STEM implementation,
// in its order; label index k (0-based) has segmentation value k + 1 (human = 1 ... plant = 23),
// which is also the ArUco marker id used by the original's Gazebo worlds.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace stem {

using SegmentationValue = std::uint16_t;
inline constexpr SegmentationValue kBackground = 0;

/// An ordered, extensible list of label names.
class LabelSet {
 public:
  /// The 23 labels of the original implementation.
  static LabelSet defaults();
  LabelSet() = default;
  /// Throws stem::Error on an empty or duplicate name.
  explicit LabelSet(std::vector<std::string> names);

  std::size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  const std::string& name(std::size_t index) const { return names_.at(index); }
  /// 0-based index of `name`, nullopt when absent.
  std::optional<std::size_t> find(std::string_view name) const;
  /// Segmentation value (index + 1) of `name`; nullopt when absent.
  std::optional<SegmentationValue> value(std::string_view name) const;
  /// Name of a segmentation value; nullopt for background or out of range.
  std::optional<std::string> nameOfValue(SegmentationValue value) const;
  /// Appends `name` if absent and returns its index.
  std::size_t add(std::string name);

 private:
  std::vector<std::string> names_;
};

}  // namespace stem

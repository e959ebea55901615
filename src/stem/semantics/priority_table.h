#pragma once
// The semantic priority function r of the paper (section "Semantic Priority Masking"): every label
// of a LabelSet has an integer priority in [1, p_max]; the target label has p_max. A PriorityTable
// turns a segmentation image into the priority mask I_p (background -> 0, label -> r(label)).
//
// YAML form (read by PriorityTable::loadFile, written by toYaml; keys other than these are errors):
//
//   p_max: 8                  # optional, default 8, must be in [1, 255]
//   target: human             # required, must be a label of the label set
//   default_priority: 1       # optional, priority of labels not listed below (default 1)
//   priorities:               # label -> integer in [1, p_max]; the target may be omitted
//     helmet: 1               #   (it always gets p_max; listing it with another value is an error)
//     blood: 8
//
// Unknown labels: a label of the label set that the table does not list gets `default_priority`
// (kDefaultUnknownPriority = 1, "unrelated to the target"); a segmentation value outside the label
// set (e.g. a stray marker id) also gets it. Background (value 0) always maps to 0 in the mask.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "stem/core/config.h"
#include "stem/core/image.h"
#include "stem/core/labels.h"

namespace stem::semantics {

/// Integer semantic priority; 0 only for "no label" in a mask.
using Priority = std::uint8_t;

class PriorityTable {
 public:
  static constexpr int kDefaultPMax = 8;
  static constexpr int kMaxPMax = 255;  // PriorityMask is uint8
  static constexpr int kDefaultUnknownPriority = 1;

  /// Every label gets `default_priority`, the target p_max. Throws stem::Error when the target is
  /// not in `labels`, p_max is outside [1, 255] or default_priority outside [1, p_max].
  PriorityTable(LabelSet labels, std::string target, int p_max = kDefaultPMax,
                int default_priority = kDefaultUnknownPriority);

  /// Built-in tables of the original implementation (stem_original.md section 6.3) over
  /// LabelSet::defaults(), target "human", p_max 8: "earthquake" and "cave" (derived there from
  /// bert-large-uncased) and "handcrafted" (the hand-written table of the hardware experiments).
  static PriorityTable earthquake();
  static PriorityTable cave();
  static PriorityTable handcrafted();
  /// Built-in table by name (one of builtinNames()); throws naming the accepted names.
  static PriorityTable builtin(std::string_view name);
  static std::vector<std::string> builtinNames();
  /// The built-in table of a scene family: "cave" for scene names starting with "cave" (cave,
  /// cave-gen:SEED), else "earthquake".
  static PriorityTable forScene(std::string_view scene_name);
  /// A built-in table name or a YAML file (loadFile with `labels`); empty: forScene(scene_name).
  static PriorityTable fromNameOrFile(const std::string& name_or_file, const LabelSet& labels,
                                      std::string_view scene_name);

  /// Reads the YAML form above. Throws stem::Error naming the file and key for unknown labels
  /// (not in `labels`), out-of-range or non-integer priorities, p_max < 1, unknown keys.
  static PriorityTable loadFile(const std::string& path, const LabelSet& labels);
  static PriorityTable loadString(const std::string& yaml, const std::string& source_name,
                                  const LabelSet& labels);
  /// Reads the table from a map node (e.g. a `priorities:` section of a larger config); calls
  /// node.finish().
  static PriorityTable fromConfig(ConfigNode& node, const LabelSet& labels);

  /// YAML form; `comments` (optional, one per label, may be empty strings) are appended to the
  /// label lines as `# ...`. Labels are listed in label-set order.
  std::string toYaml(const std::vector<std::string>& comments = {}) const;

  /// Sets the priority of a non-target label; throws for unknown labels, priorities outside
  /// [1, p_max], or a target priority other than p_max.
  void set(std::string_view label, int priority);

  int pMax() const { return p_max_; }
  int defaultPriority() const { return default_priority_; }
  const std::string& target() const { return target_; }
  SegmentationValue targetValue() const { return target_value_; }
  const LabelSet& labels() const { return labels_; }

  /// Priority of a label name; throws stem::Error when the label is not in the label set.
  int priority(std::string_view label) const;
  /// Priority of a segmentation value: 0 for background, the default for values outside the set.
  Priority priorityOfValue(SegmentationValue value) const {
    if (value == kBackground) return 0;
    return value < lookup_.size() ? lookup_[value] : static_cast<Priority>(default_priority_);
  }
  /// Lookup array indexed by segmentation value (size labels().size() + 1, [0] = 0).
  const std::vector<Priority>& lookup() const { return lookup_; }

  /// The priority mask I_p of a label image (same size).
  PriorityMask mask(const LabelImage& labels) const;
  /// Same, writing into `out` (resized only when its shape differs; no allocation otherwise).
  void mask(const LabelImage& labels, PriorityMask& out) const;

 private:
  LabelSet labels_;
  std::string target_;
  SegmentationValue target_value_ = 0;
  int p_max_ = kDefaultPMax;
  int default_priority_ = kDefaultUnknownPriority;
  std::vector<Priority> lookup_;
};

/// Reads a label list: one label per line, surrounding blanks trimmed, empty lines and lines
/// starting with '#' ignored (the original's labels.txt). Throws naming the file on I/O errors,
/// duplicates or an empty list.
LabelSet loadLabelFile(const std::string& path);

}  // namespace stem::semantics

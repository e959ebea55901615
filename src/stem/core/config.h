#pragma once
// YAML configuration reading at the edge (apps, scene loader). A ConfigNode wraps one YAML map
// and remembers which keys were read; finish() turns every key that was never read into an error
// naming the file and the full key path, so a typo in a config file never goes unnoticed.
//
//   stem::ConfigNode root = stem::ConfigNode::loadFile("config/stem.yaml");
//   map::OccupancyConfig map;
//   if (auto node = root.child("map")) {
//     node->read("resolution_m", map.resolution_m);
//     node->finish();
//   }
//   root.finish();
//   map.validate();
//
// yaml-cpp stays inside config.cpp: no header of stem includes it (issue 18). read() accepts bool,
// the integer types, float, double, std::string and std::vector of double, int or std::string.

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "stem/core/error.h"
#include "stem/core/types.h"

namespace stem {

class ConfigNode {
 public:
  /// Parses a YAML file; throws stem::Error naming the file on I/O or syntax errors, or when the
  /// top level is not a map.
  static ConfigNode loadFile(const std::string& path);
  /// Parses YAML text; `source_name` stands in for the file name in messages.
  static ConfigNode loadString(const std::string& text, const std::string& source_name);

  const std::string& source() const { return source_; }
  /// Dotted key path of this node from the document root ("" for the root).
  const std::string& path() const { return path_; }
  bool has(const std::string& key) const;
  /// All keys of the map, in file order.
  std::vector<std::string> keys() const;

  /// Reads `key` into `value` if present (returns true); leaves `value` untouched otherwise.
  /// Throws stem::Error "<file>: <path.key>: expected <type>" on a type mismatch.
  template <typename T>
  bool read(const std::string& key, T& value);
  /// Reads a required key; throws when it is missing.
  template <typename T>
  T require(const std::string& key);
  /// Reads a 3-vector written as [x, y, z].
  bool readVec3(const std::string& key, Vec3& value);

  /// Nested map at `key` (marked as read), or nullopt when absent. Throws if not a map.
  std::optional<ConfigNode> child(const std::string& key);
  /// Reads a 2-vector written as [x, y].
  bool readVec2(const std::string& key, Vec2& value);
  /// True when `key` is present and a single value (not a list or a map).
  bool isScalar(const std::string& key) const;
  /// The maps of the list at `key` (marked as read), each a ConfigNode with the path
  /// "<path.key>[i]"; empty when absent. Throws if it is not a list or an element not a map.
  std::vector<ConfigNode> mapList(const std::string& key);
  /// The single values of the list at `key` (marked as read); empty when absent. Throws if it is
  /// not a list, and "<file>: <path.key>: <not_scalar>" if an element is a list or a map.
  std::vector<std::string> scalarList(const std::string& key, const char* not_scalar);
  /// Marks a key as handled without reading it (for keys consumed elsewhere).
  void markRead(const std::string& key) { noteRead(key, false); }

  /// Throws stem::Error listing every key of this map that was never read.
  void finish() const;

  /// "<file>: <path.key>" for error messages.
  std::string where(const std::string& key) const;

 private:
  struct Yaml;  // the wrapped YAML map (config.cpp)
  ConfigNode(std::shared_ptr<const Yaml> node, std::string source, std::string path);
  /// Marks `key` as read (and tells a live ConfigKeyRecorder; `section`: a nested map).
  void noteRead(const std::string& key, bool section);
  std::string typeError(const std::string& key, const char* expected) const;
  /// readVec2 / readVec3: a list of exactly `count` numbers into values[0..count).
  bool readNumbers(const std::string& key, double* values, int count, const char* expected);

  std::shared_ptr<const Yaml> node_;
  std::string source_;
  std::string path_;
  std::set<std::string> read_keys_;
};

/// Records the full key path of every key any ConfigNode reads while it lives ("gain.belief" for
/// a nested map is recorded as a section), so a test can list the keys a reader accepts (e.g.
/// against docs/parameters.md). One recorder at a time (throws otherwise); not thread-safe.
class ConfigKeyRecorder {
 public:
  ConfigKeyRecorder();
  ~ConfigKeyRecorder();
  ConfigKeyRecorder(const ConfigKeyRecorder&) = delete;
  ConfigKeyRecorder& operator=(const ConfigKeyRecorder&) = delete;
  const std::set<std::string>& values() const { return values_; }
  const std::set<std::string>& sections() const { return sections_; }

 private:
  friend class ConfigNode;
  std::set<std::string> values_;
  std::set<std::string> sections_;
};

template <typename T>
T ConfigNode::require(const std::string& key) {
  T value{};
  if (!read(key, value)) fail(where(key), ": required key is missing");
  return value;
}

}  // namespace stem

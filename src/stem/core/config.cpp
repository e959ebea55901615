#include "stem/core/config.h"

#include <yaml-cpp/yaml.h>

#include <sstream>
#include <type_traits>

namespace stem {

struct ConfigNode::Yaml {
  YAML::Node node;
};

namespace {
/// The text of a map key; a key that is itself a list or map (`? [a, b] : 1`) is an error.
std::string keyText(const YAML::Node& key, const std::string& source, const std::string& path) {
  if (!key.IsScalar()) {
    fail(source, ": ", path.empty() ? "top level" : path, ": line ", key.Mark().line + 1,
         ": keys must be plain names, not lists or maps");
  }
  return key.Scalar();
}

}  // namespace

ConfigNode::ConfigNode(std::shared_ptr<const Yaml> node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {
  if (!node_->node.IsMap()) {
    fail(source_, ": ", path_.empty() ? "top level" : path_, ": expected a map");
  }
}

namespace {
/// The document root as a map (an empty document is an empty map).
YAML::Node checkedRoot(YAML::Node node, const std::string& source) {
  if (!node.IsDefined() || node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) fail(source, ": top level must be a map of keys");
  return node;
}
}  // namespace

ConfigNode ConfigNode::loadFile(const std::string& path) {
  YAML::Node node;
  try {
    node = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    fail(path, ": cannot open file");
  } catch (const YAML::Exception& e) {
    fail(path, ": YAML syntax error at line ", e.mark.line + 1, ", column ", e.mark.column + 1,
         ": ", e.msg);
  }
  return ConfigNode(std::make_shared<const Yaml>(Yaml{checkedRoot(node, path)}), path, "");
}

ConfigNode ConfigNode::loadString(const std::string& text, const std::string& source_name) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source_name, ": YAML syntax error at line ", e.mark.line + 1, ", column ",
         e.mark.column + 1, ": ", e.msg);
  }
  return ConfigNode(std::make_shared<const Yaml>(Yaml{checkedRoot(node, source_name)}), source_name,
                    "");
}

bool ConfigNode::has(const std::string& key) const {
  const YAML::Node item = node_->node[key];
  return item.IsDefined();
}

namespace {
ConfigKeyRecorder* g_key_recorder = nullptr;  // the live recorder, if any
}  // namespace

ConfigKeyRecorder::ConfigKeyRecorder() {
  if (g_key_recorder) fail("ConfigKeyRecorder: another recorder is live (one at a time)");
  g_key_recorder = this;
}

ConfigKeyRecorder::~ConfigKeyRecorder() { g_key_recorder = nullptr; }

void ConfigNode::noteRead(const std::string& key, bool section) {
  read_keys_.insert(key);
  if (!g_key_recorder) return;
  const std::string full = path_.empty() ? key : path_ + "." + key;
  (section ? g_key_recorder->sections_ : g_key_recorder->values_).insert(full);
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  for (const auto& item : node_->node) out.push_back(keyText(item.first, source_, path_));
  return out;
}

bool ConfigNode::readNumbers(const std::string& key, double* values, int count,
                             const char* expected) {
  noteRead(key, false);
  const YAML::Node item = node_->node[key];
  if (!item.IsDefined() || item.IsNull()) return false;
  if (!item.IsSequence() || item.size() != static_cast<std::size_t>(count)) {
    fail(typeError(key, expected));
  }
  try {
    for (int i = 0; i < count; ++i) values[i] = item[i].as<double>();
  } catch (const YAML::Exception&) {
    fail(typeError(key, expected));
  }
  return true;
}

bool ConfigNode::readVec3(const std::string& key, Vec3& value) {
  return readNumbers(key, value.data(), 3, "a list of 3 numbers [x, y, z]");
}

std::optional<ConfigNode> ConfigNode::child(const std::string& key) {
  noteRead(key, true);
  const YAML::Node item = node_->node[key];
  if (!item.IsDefined() || item.IsNull()) return std::nullopt;
  if (!item.IsMap()) fail(typeError(key, "a map of keys"));
  return ConfigNode(std::make_shared<const Yaml>(Yaml{item}), source_,
                    path_.empty() ? key : path_ + "." + key);
}

bool ConfigNode::readVec2(const std::string& key, Vec2& value) {
  return readNumbers(key, value.data(), 2, "a list of 2 numbers [x, y]");
}

bool ConfigNode::isScalar(const std::string& key) const {
  const YAML::Node item = node_->node[key];
  return item.IsDefined() && item.IsScalar();
}

namespace {
/// Elements of the list at `key` of `node`; empty when absent; `error` when it is not a list.
template <typename Error>
std::vector<YAML::Node> listElements(const YAML::Node& node, const std::string& key, Error error) {
  const YAML::Node item = node[key];
  std::vector<YAML::Node> out;
  if (!item.IsDefined() || item.IsNull()) return out;
  if (!item.IsSequence()) error();
  for (const auto& element : item) out.push_back(element);
  return out;
}
}  // namespace

std::vector<ConfigNode> ConfigNode::mapList(const std::string& key) {
  noteRead(key, false);
  const auto elements = listElements(node_->node, key, [&] { fail(typeError(key, "a list")); });
  const std::string base = path_.empty() ? key : path_ + "." + key;
  std::vector<ConfigNode> out;
  out.reserve(elements.size());
  for (std::size_t i = 0; i < elements.size(); ++i) {
    out.push_back(ConfigNode(std::make_shared<const Yaml>(Yaml{elements[i]}), source_,
                             base + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::vector<std::string> ConfigNode::scalarList(const std::string& key, const char* not_scalar) {
  noteRead(key, false);
  const auto elements = listElements(node_->node, key, [&] { fail(typeError(key, "a list")); });
  std::vector<std::string> out;
  out.reserve(elements.size());
  for (const YAML::Node& element : elements) {
    if (!element.IsScalar()) fail(where(key), ": ", not_scalar);
    out.push_back(element.Scalar());
  }
  return out;
}

void ConfigNode::finish() const {
  std::vector<std::string> unknown;
  for (const auto& item : node_->node) {
    const std::string key = keyText(item.first, source_, path_);
    if (!read_keys_.count(key)) unknown.push_back(key);
  }
  if (unknown.empty()) return;
  std::ostringstream message;
  message << source_ << ": unknown key" << (unknown.size() > 1 ? "s" : "") << " ";
  for (std::size_t i = 0; i < unknown.size(); ++i) {
    message << (i ? ", " : "") << "'" << (path_.empty() ? unknown[i] : path_ + "." + unknown[i])
            << "'";
  }
  std::vector<std::string> known(read_keys_.begin(), read_keys_.end());
  message << " (accepted here: ";
  for (std::size_t i = 0; i < known.size(); ++i) message << (i ? ", " : "") << known[i];
  message << ")";
  throw Error(message.str());
}

template <typename T>
bool ConfigNode::read(const std::string& key, T& value) {
  noteRead(key, false);
  const YAML::Node item = node_->node[key];
  if (!item.IsDefined() || item.IsNull()) return false;
  try {
    value = item.as<T>();
  } catch (const YAML::Exception&) {
    if constexpr (std::is_same_v<T, bool>) {
      fail(typeError(key, "a boolean (true/false)"));
    } else if constexpr (std::is_integral_v<T>) {
      fail(typeError(key, "an integer"));
    } else if constexpr (std::is_floating_point_v<T>) {
      fail(typeError(key, "a number"));
    } else if constexpr (std::is_same_v<T, std::string>) {
      fail(typeError(key, "a string"));
    } else {
      fail(typeError(key, "a value of another type"));
    }
  }
  return true;
}

template bool ConfigNode::read(const std::string&, bool&);
template bool ConfigNode::read(const std::string&, int&);
template bool ConfigNode::read(const std::string&, unsigned&);
template bool ConfigNode::read(const std::string&, long&);
template bool ConfigNode::read(const std::string&, unsigned long&);
template bool ConfigNode::read(const std::string&, long long&);
template bool ConfigNode::read(const std::string&, unsigned long long&);
template bool ConfigNode::read(const std::string&, float&);
template bool ConfigNode::read(const std::string&, double&);
template bool ConfigNode::read(const std::string&, std::string&);
template bool ConfigNode::read(const std::string&, std::vector<double>&);
template bool ConfigNode::read(const std::string&, std::vector<int>&);
template bool ConfigNode::read(const std::string&, std::vector<std::string>&);

std::string ConfigNode::where(const std::string& key) const {
  return source_ + ": " + (path_.empty() ? key : path_ + "." + key);
}

std::string ConfigNode::typeError(const std::string& key, const char* expected) const {
  std::ostringstream message;
  message << where(key) << ": expected " << expected;
  const YAML::Node item = node_->node[key];
  if (item.IsScalar()) message << ", got '" << item.Scalar() << "'";
  return message.str();
}

}  // namespace stem

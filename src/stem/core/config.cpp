#include "stem/core/config.h"

#include <sstream>

namespace stem {

namespace {
/// The text of a map key; a key that is itself a list or map (`? [a, b] : 1`) is an error.
std::string keyText(const YAML::Node& key, const std::string& source, const std::string& path) {
  if (!key.IsScalar()) {
    fail(source, ": ", path.empty() ? "top level" : path, ": line ", key.Mark().line + 1,
         ": keys must be plain names, not lists or maps");
  }
  return key.Scalar();
}

ConfigNode checkedRoot(YAML::Node node, const std::string& source) {
  if (!node.IsDefined() || node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) fail(source, ": top level must be a map of keys");
  return ConfigNode(node, source, "");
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
  return checkedRoot(node, path);
}

ConfigNode ConfigNode::loadString(const std::string& text, const std::string& source_name) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(source_name, ": YAML syntax error at line ", e.mark.line + 1, ", column ",
         e.mark.column + 1, ": ", e.msg);
  }
  return checkedRoot(node, source_name);
}

ConfigNode::ConfigNode(YAML::Node node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {
  if (!node_.IsMap()) fail(source_, ": ", path_.empty() ? "top level" : path_, ": expected a map");
}

bool ConfigNode::has(const std::string& key) const {
  const YAML::Node item = node_[key];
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
  for (const auto& item : node_) out.push_back(keyText(item.first, source_, path_));
  return out;
}

bool ConfigNode::readVec3(const std::string& key, Vec3& value) {
  noteRead(key, false);
  const YAML::Node item = node_[key];
  if (!item.IsDefined() || item.IsNull()) return false;
  if (!item.IsSequence() || item.size() != 3) fail(typeError(key, "a list of 3 numbers [x, y, z]"));
  try {
    for (int i = 0; i < 3; ++i) value[i] = item[i].as<double>();
  } catch (const YAML::Exception&) {
    fail(typeError(key, "a list of 3 numbers [x, y, z]"));
  }
  return true;
}

std::optional<ConfigNode> ConfigNode::child(const std::string& key) {
  noteRead(key, true);
  const YAML::Node item = node_[key];
  if (!item.IsDefined() || item.IsNull()) return std::nullopt;
  if (!item.IsMap()) fail(typeError(key, "a map of keys"));
  return ConfigNode(item, source_, path_.empty() ? key : path_ + "." + key);
}

std::vector<YAML::Node> ConfigNode::list(const std::string& key) {
  noteRead(key, false);
  const YAML::Node item = node_[key];
  std::vector<YAML::Node> out;
  if (!item.IsDefined() || item.IsNull()) return out;
  if (!item.IsSequence()) fail(typeError(key, "a list"));
  for (const auto& element : item) out.push_back(element);
  return out;
}

void ConfigNode::finish() const {
  std::vector<std::string> unknown;
  for (const auto& item : node_) {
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

std::string ConfigNode::where(const std::string& key) const {
  return source_ + ": " + (path_.empty() ? key : path_ + "." + key);
}

std::string ConfigNode::typeError(const std::string& key, const char* expected) const {
  std::ostringstream message;
  message << where(key) << ": expected " << expected;
  const YAML::Node item = node_[key];
  if (item.IsScalar()) message << ", got '" << item.Scalar() << "'";
  return message.str();
}

}  // namespace stem

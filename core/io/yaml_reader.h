#pragma once
// Strict reading of YAML mappings: every key must be known, every value of the right
// type; each problem is reported as "<file>: <path>: <problem>". yaml-cpp throws; this
// wrapper never does.
#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/common/result.h"

namespace sonarfleet::io {

class YamlErrors {
 public:
  explicit YamlErrors(std::string file) : file_(std::move(file)) {}
  void Add(const std::string& path, const std::string& problem);
  bool empty() const { return messages_.empty(); }
  // All problems, one per line.
  std::string ToString() const;
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::vector<std::string> messages_;
};

// Parses a file; on failure the Result names the file and the parser's complaint.
Result<YAML::Node> LoadYamlFile(const std::string& path);

class YamlMap {
 public:
  // `path` locates the node for messages, e.g. "robots[2]" ("" for the document root).
  YamlMap(const YAML::Node& node, std::string path, YamlErrors* errors);
  ~YamlMap();  // reports keys that were never read
  YamlMap(const YamlMap&) = delete;
  YamlMap& operator=(const YamlMap&) = delete;

  bool valid() const { return valid_; }
  bool Has(const std::string& key) const;
  // Read a scalar; Required reports a missing key, Optional keeps *out unchanged.
  template <typename T>
  bool Required(const std::string& key, T* out);
  template <typename T>
  bool Optional(const std::string& key, T* out);
  // A child node (marks the key as known); null node when absent.
  YAML::Node Child(const std::string& key);
  std::string PathOf(const std::string& key) const {
    return path_.empty() ? key : key.empty() ? path_ : path_ + "." + key;
  }
  YamlErrors* errors() const { return errors_; }

 private:
  template <typename T>
  bool Read(const std::string& key, T* out, bool required);

  YAML::Node node_;
  std::string path_;
  YamlErrors* errors_;
  bool valid_ = true;
  std::set<std::string> known_;
};

// Reads a fixed-size numeric list such as [x, y, theta]; reports size/type problems.
bool ReadVector(const YAML::Node& node, const std::string& path, size_t size, std::vector<double>* out,
                YamlErrors* errors);

template <typename T>
bool YamlMap::Read(const std::string& key, T* out, bool required) {
  known_.insert(key);
  if (!valid_) return false;
  const YAML::Node child = node_[key];
  if (!child.IsDefined() || child.IsNull()) {
    if (required) errors_->Add(PathOf(key), "missing required key");
    return false;
  }
  try {
    *out = child.as<T>();
    return true;
  } catch (const YAML::Exception&) {
    errors_->Add(PathOf(key), "wrong type for value '" + (child.IsScalar() ? child.Scalar() : std::string("<non-scalar>")) + "'");
    return false;
  }
}

template <typename T>
bool YamlMap::Required(const std::string& key, T* out) {
  return Read(key, out, true);
}

template <typename T>
bool YamlMap::Optional(const std::string& key, T* out) {
  return Read(key, out, false);
}

}  // namespace sonarfleet::io

#include "core/io/yaml_reader.h"

#include <fstream>

namespace sonarfleet::io {

void YamlErrors::Add(const std::string& path, const std::string& problem) {
  messages_.push_back(file_ + ": " + (path.empty() ? "" : path + ": ") + problem);
}

std::string YamlErrors::ToString() const {
  std::string out;
  for (const auto& m : messages_) {
    if (!out.empty()) out += "\n";
    out += m;
  }
  return out;
}

Result<YAML::Node> LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Result<YAML::Node>::Failure(path + ": cannot open file");
  try {
    YAML::Node node = YAML::Load(in);
    if (!node.IsDefined() || node.IsNull()) return Result<YAML::Node>::Failure(path + ": file is empty");
    return node;
  } catch (const YAML::Exception& e) {
    return Result<YAML::Node>::Failure(path + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                                       ": " + e.msg);
  }
}

YamlMap::YamlMap(const YAML::Node& node, std::string path, YamlErrors* errors)
    : node_(node), path_(std::move(path)), errors_(errors) {
  if (!node_.IsMap()) {
    errors_->Add(path_, "expected a mapping of key: value");
    valid_ = false;
  }
}

YamlMap::~YamlMap() {
  if (!valid_) return;
  for (const auto& kv : node_) {
    std::string key;
    try {
      key = kv.first.as<std::string>();
    } catch (const YAML::Exception&) {
      errors_->Add(path_, "non-scalar key");
      continue;
    }
    if (!known_.count(key)) errors_->Add(path_, "unknown key '" + key + "'");
  }
}

bool YamlMap::Has(const std::string& key) const { return valid_ && node_[key].IsDefined() && !node_[key].IsNull(); }

YAML::Node YamlMap::Child(const std::string& key) {
  known_.insert(key);
  if (!valid_) return YAML::Node();
  return node_[key];
}

bool ReadVector(const YAML::Node& node, const std::string& path, size_t size, std::vector<double>* out,
                YamlErrors* errors) {
  if (!node.IsSequence() || node.size() != size) {
    errors->Add(path, "expected a list of " + std::to_string(size) + " numbers");
    return false;
  }
  out->clear();
  try {
    for (const auto& v : node) out->push_back(v.as<double>());
  } catch (const YAML::Exception&) {
    errors->Add(path, "expected numbers");
    return false;
  }
  return true;
}

}  // namespace sonarfleet::io

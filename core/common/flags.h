#pragma once
// Minimal strict command-line parsing for the project's executables:
// `--name value`, `--name=value` and boolean `--name`. Unknown flags are errors.
#include <map>
#include <set>
#include <string>
#include <vector>

namespace sonarfleet {

class Flags {
 public:
  // `booleans` are flags that take no value.
  Flags(int argc, char** argv, std::set<std::string> booleans = {});
  bool Has(const std::string& name);
  std::string String(const std::string& name, const std::string& fallback);
  double Double(const std::string& name, double fallback);
  long long Int(const std::string& name, long long fallback);
  bool Bool(const std::string& name);
  const std::vector<std::string>& positional() const { return positional_; }
  // Problems found so far plus every flag given but never asked for; empty if none.
  std::string Errors() const;

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> booleans_;
  std::set<std::string> used_;
  std::vector<std::string> positional_;
  mutable std::vector<std::string> errors_;
};

}  // namespace sonarfleet

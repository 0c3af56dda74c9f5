#include "core/common/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace sonarfleet {

Flags::Flags(int argc, char** argv, std::set<std::string> booleans) : booleans_(std::move(booleans)) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) != 0 || a.size() == 2) {
      positional_.push_back(a);
      continue;
    }
    a = a.substr(2);
    const auto eq = a.find('=');
    if (eq != std::string::npos) {
      values_[a.substr(0, eq)] = a.substr(eq + 1);
    } else if (booleans_.count(a)) {
      values_[a] = "true";
    } else if (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
      values_[a] = argv[++i];
    } else {
      errors_.push_back("--" + a + " needs a value");
    }
  }
}

bool Flags::Has(const std::string& name) {
  used_.insert(name);
  return values_.count(name) > 0;
}

std::string Flags::String(const std::string& name, const std::string& fallback) {
  return Has(name) ? values_[name] : fallback;
}

double Flags::Double(const std::string& name, double fallback) {
  if (!Has(name)) return fallback;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(values_[name].c_str(), &end);
  if (end == values_[name].c_str() || *end != '\0' || !std::isfinite(v)) {
    errors_.push_back("--" + name + ": '" + values_[name] + "' is not a number");
    return fallback;
  }
  if (errno == ERANGE) {
    errors_.push_back("--" + name + ": '" + values_[name] + "' is out of range");
    return fallback;
  }
  return v;
}

long long Flags::Int(const std::string& name, long long fallback) {
  if (!Has(name)) return fallback;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(values_[name].c_str(), &end, 10);
  if (end == values_[name].c_str() || *end != '\0') {
    errors_.push_back("--" + name + ": '" + values_[name] + "' is not an integer");
    return fallback;
  }
  if (errno == ERANGE) {
    errors_.push_back("--" + name + ": '" + values_[name] + "' is out of range");
    return fallback;
  }
  return v;
}

bool Flags::Bool(const std::string& name) {
  if (!Has(name)) return false;
  const std::string& v = values_[name];
  if (v == "true" || v == "1" || v == "yes") return true;
  if (v != "false" && v != "0" && v != "no") errors_.push_back("--" + name + ": '" + v + "' is not a boolean");
  return false;
}

std::string Flags::Errors() const {
  std::string out;
  for (const auto& e : errors_) out += (out.empty() ? "" : "; ") + e;
  for (const auto& kv : values_)
    if (!used_.count(kv.first)) out += (out.empty() ? "" : "; ") + ("unknown flag --" + kv.first);
  return out;
}

}  // namespace sonarfleet

#pragma once
// Splits command-line lists such as "r0,r1,r2" (empty items are dropped) and text
// lines into whitespace-separated tokens.
#include <sstream>
#include <string>
#include <vector>

namespace sonarfleet {

inline std::vector<std::string> Split(const std::string& text, char separator = ',') {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, separator);)
    if (!item.empty()) out.push_back(item);
  return out;
}

inline std::vector<std::string> SplitWhitespace(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string item; in >> item;) out.push_back(item);
  return out;
}

}  // namespace sonarfleet

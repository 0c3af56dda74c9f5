// Pins the fingerprint (getHash()) of every sonarfleet LCM type against
// lcmtypes/fingerprints.txt. LCM has no schema evolution: a peer built with another
// fingerprint silently drops the message, so an existing type must never change.
#include <gtest/gtest.h>
#include <sonarfleet/all_types.h>

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace sonarfleet::bridge {
namespace {

const std::string kFingerprintsPath =
    std::string(SONARFLEET_SOURCE_DIR) + "/lcmtypes/fingerprints.txt";
const std::string kReadmePath = std::string(SONARFLEET_SOURCE_DIR) + "/lcmtypes/README.md";

using Fingerprints = std::map<std::string, uint64_t>;  // sorted by type name, like the file

Fingerprints Actual() {
  Fingerprints f;
#define SONARFLEET_ADD_FINGERPRINT(T) f[#T] = static_cast<uint64_t>(sonarfleet::T::getHash());
  SONARFLEET_FOR_EACH_LCM_TYPE(SONARFLEET_ADD_FINGERPRINT)
#undef SONARFLEET_ADD_FINGERPRINT
  return f;
}

std::string Format(const Fingerprints& f) {
  std::string out;
  char line[160];
  for (const auto& [name, hash] : f) {
    std::snprintf(line, sizeof(line), "%s 0x%016" PRIx64 "\n", name.c_str(), hash);
    out += line;
  }
  return out;
}

// Parses "name 0x<16 hex digits>" lines; '#' starts a comment line. Every problem
// is appended to *errors with its line number.
Fingerprints Parse(std::istream& in, std::string* errors) {
  Fingerprints f;
  std::string line;
  std::string previous;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string name, hex, rest;
    ls >> name >> hex;
    const bool shape_ok = !name.empty() && hex.size() == 18 && hex.compare(0, 2, "0x") == 0 &&
                          hex.find_first_not_of("0123456789abcdef", 2) == std::string::npos &&
                          !(ls >> rest);
    if (!shape_ok) {
      *errors += "line " + std::to_string(n) +
                 ": expected 'type_name 0x<16 lowercase hex digits>': " + line + "\n";
      continue;
    }
    if (!previous.empty() && name <= previous) {
      *errors +=
          "line " + std::to_string(n) + ": " + name + " is not sorted after " + previous + "\n";
    }
    previous = name;
    f[name] = std::stoull(hex.substr(2), nullptr, 16);
  }
  return f;
}

TEST(LcmFingerprint, EveryTypeIsPinned) {
  std::ifstream in(kFingerprintsPath);
  ASSERT_TRUE(in) << "cannot read " << kFingerprintsPath;
  std::string errors;
  const Fingerprints expected = Parse(in, &errors);
  const Fingerprints actual = Actual();
  ASSERT_FALSE(actual.empty());

  for (const auto& [name, hash] : actual) {
    const auto it = expected.find(name);
    if (it == expected.end()) {
      errors += name + ": not listed (a new type: add its line)\n";
    } else if (it->second != hash) {
      errors += name +
                ": fingerprint changed, a PROTOCOL BREAK: restore the type and add a new type on a "
                "new channel instead\n";
    }
  }
  for (const auto& entry : expected) {
    if (actual.count(entry.first) == 0) {
      errors += entry.first +
                ": listed but no such type (removed or renamed: types on main are frozen)\n";
    }
  }
  EXPECT_TRUE(errors.empty()) << kFingerprintsPath << ":\n"
                              << errors << "\nActual fingerprints (paste below the header):\n"
                              << Format(actual);
}

TEST(LcmFingerprint, EveryTypeIsDocumented) {
  std::ifstream in(kReadmePath);
  ASSERT_TRUE(in) << "cannot read " << kReadmePath;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string readme = ss.str();
  for (const auto& entry : Actual()) {
    EXPECT_NE(readme.find("`" + entry.first + "`"), std::string::npos)
        << kReadmePath << " does not describe " << entry.first;
  }
}

// The fingerprint is what encode() writes first and decode() checks.
TEST(LcmFingerprint, IsTheEncodedPrefix) {
  sonarfleet::pose2d_t pose{};
  uint8_t buf[64];
  const int n = pose.encode(buf, 0, sizeof(buf));
  ASSERT_EQ(n, pose.getEncodedSize());
  uint64_t prefix = 0;
  for (int i = 0; i < 8; ++i) prefix = (prefix << 8) | buf[i];  // big-endian
  EXPECT_EQ(prefix, static_cast<uint64_t>(sonarfleet::pose2d_t::getHash()));
}

}  // namespace
}  // namespace sonarfleet::bridge

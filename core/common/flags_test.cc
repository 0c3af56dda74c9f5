// Strict command-line parsing: value forms, booleans, positionals, conversions and the
// errors for malformed values and unknown flags.
#include "core/common/flags.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace sonarfleet {
namespace {

// argv as the C runtime hands it over (program name first).
class Argv {
 public:
  explicit Argv(std::vector<std::string> args) : storage_(std::move(args)) {
    storage_.insert(storage_.begin(), "prog");
    for (auto& s : storage_) ptrs_.push_back(s.data());
    ptrs_.push_back(nullptr);
  }
  int argc() const { return static_cast<int>(storage_.size()); }
  char** argv() { return ptrs_.data(); }

 private:
  std::vector<std::string> storage_;
  std::vector<char*> ptrs_;
};

Flags Parse(std::vector<std::string> args, std::set<std::string> booleans = {}) {
  Argv a(std::move(args));
  return Flags(a.argc(), a.argv(), std::move(booleans));
}

TEST(FlagsTest, ValueForms) {
  Flags f = Parse({"--map", "maps/a.yaml", "--rate=20", "--url=udpm://239.255.76.67:7667?ttl=0"});
  EXPECT_TRUE(f.Has("map"));
  EXPECT_EQ(f.String("map", "x"), "maps/a.yaml");
  EXPECT_EQ(f.Int("rate", 0), 20);
  // Only the first '=' separates name and value.
  EXPECT_EQ(f.String("url", ""), "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(f.Errors(), "");
}

TEST(FlagsTest, FallbacksWhenAbsent) {
  Flags f = Parse({});
  EXPECT_FALSE(f.Has("x"));
  EXPECT_EQ(f.String("s", "dflt"), "dflt");
  EXPECT_EQ(f.Double("d", 2.5), 2.5);
  EXPECT_EQ(f.Int("i", -7), -7);
  EXPECT_FALSE(f.Bool("b"));
  EXPECT_EQ(f.Errors(), "");
}

TEST(FlagsTest, NumbersIncludingNegativeValues) {
  Flags f = Parse({"--x", "-1.5", "--n", "-42", "--e=1e-3"});
  EXPECT_EQ(f.Double("x", 0), -1.5);
  EXPECT_EQ(f.Int("n", 0), -42);
  EXPECT_EQ(f.Double("e", 0), 1e-3);
  EXPECT_EQ(f.Errors(), "");
}

TEST(FlagsTest, BooleansTakeNoValue) {
  Flags f = Parse({"--verbose", "input.log", "--lockstep=false", "--fast=yes"}, {"verbose", "lockstep", "fast"});
  EXPECT_TRUE(f.Bool("verbose"));
  EXPECT_FALSE(f.Bool("lockstep"));
  EXPECT_TRUE(f.Bool("fast"));
  EXPECT_EQ(f.positional(), std::vector<std::string>{"input.log"});
  EXPECT_EQ(f.Errors(), "");
}

TEST(FlagsTest, Positionals) {
  Flags f = Parse({"a", "-x", "--", "b", "--k", "v", "c"});
  EXPECT_EQ(f.positional(), (std::vector<std::string>{"a", "-x", "--", "b", "c"}));
  EXPECT_EQ(f.String("k", ""), "v");
  EXPECT_EQ(f.Errors(), "");
}

TEST(FlagsTest, MalformedValuesAreErrorsAndFallBack) {
  Flags f = Parse({"--d", "abc", "--i", "12x", "--j=3.5", "--b=perhaps", "--e="});
  EXPECT_EQ(f.Double("d", 1.0), 1.0);
  EXPECT_EQ(f.Int("i", 2), 2);
  EXPECT_EQ(f.Int("j", 3), 3);
  EXPECT_FALSE(f.Bool("b"));
  EXPECT_EQ(f.Double("e", 4.0), 4.0);
  EXPECT_EQ(f.Errors(),
            "--d: 'abc' is not a number; --i: '12x' is not an integer; --j: '3.5' is not an integer; "
            "--b: 'perhaps' is not a boolean; --e: '' is not a number");
}

TEST(FlagsTest, MissingValueAtTheEnd) {
  Flags f = Parse({"--a", "1", "--map"});
  EXPECT_EQ(f.Int("a", 0), 1);
  EXPECT_FALSE(f.Has("map"));
  EXPECT_EQ(f.Errors(), "--map needs a value");
}

TEST(FlagsTest, UnknownFlagsAreThoseNeverAskedFor) {
  Flags f = Parse({"--map", "m.yaml", "--mpa", "typo.yaml", "--zz=1"});
  EXPECT_EQ(f.String("map", ""), "m.yaml");
  EXPECT_EQ(f.Errors(), "unknown flag --mpa; unknown flag --zz");
  // Asking (even with Has) marks a flag as known.
  EXPECT_TRUE(f.Has("mpa"));
  EXPECT_EQ(f.Errors(), "unknown flag --zz");
}

TEST(FlagsTest, OutOfRangeIntegerIsAnError) {
  // strtoll saturates at LLONG_MAX and sets ERANGE; a strict parser must not hand back a
  // silently clamped number.
  Flags f = Parse({"--seed", "99999999999999999999"});
  const long long v = f.Int("seed", 5);
  EXPECT_NE(f.Errors(), "") << "parsed as " << v;
  EXPECT_EQ(v, 5);
}

TEST(FlagsTest, OutOfRangeDoubleIsAnError) {
  Flags f = Parse({"--rate", "1e999"});
  const double v = f.Double("rate", 10.0);
  EXPECT_NE(f.Errors(), "") << "parsed as " << v;
  EXPECT_EQ(v, 10.0);
}

}  // namespace
}  // namespace sonarfleet

// Result<T>: a value or the reason there is none; Status for operations without a value.
#include "core/common/result.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

namespace sonarfleet {
namespace {

Result<int> ParsePositive(int v) {
  if (v <= 0) return Result<int>::Failure("not positive: " + std::to_string(v));
  return v;  // implicit by design
}

TEST(ResultTest, Value) {
  const Result<int> r = ParsePositive(3);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(static_cast<bool>(r));
  EXPECT_EQ(r.value(), 3);
  EXPECT_EQ(*r, 3);
  EXPECT_TRUE(r.error().empty());
}

TEST(ResultTest, Failure) {
  const Result<int> r = ParsePositive(-2);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(static_cast<bool>(r));
  EXPECT_EQ(r.error(), "not positive: -2");
}

TEST(ResultTest, FailureWithEmptyMessageIsStillAFailure) {
  const auto r = Result<std::string>::Failure("");
  EXPECT_FALSE(r.ok());
}

TEST(ResultTest, AccessAndMutation) {
  Result<std::vector<int>> r(std::vector<int>{1, 2});
  r->push_back(3);
  (*r).push_back(4);
  r.value().push_back(5);
  EXPECT_EQ(r->size(), 5u);
  const auto& cr = r;
  EXPECT_EQ(cr->back(), 5);
  EXPECT_EQ((*cr)[0], 1);
}

TEST(ResultTest, MovesMoveOnlyValuesOut) {
  Result<std::unique_ptr<int>> r(std::make_unique<int>(9));
  ASSERT_TRUE(r.ok());
  std::unique_ptr<int> p = std::move(r).value();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(*p, 9);
}

TEST(StatusTest, OkAndFailure) {
  const Status ok = OkStatus();
  EXPECT_TRUE(ok.ok());
  EXPECT_TRUE(ok.error().empty());
  const Status bad = Status::Failure("disk full");
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), "disk full");
}

}  // namespace
}  // namespace sonarfleet

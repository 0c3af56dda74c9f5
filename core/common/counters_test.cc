// Named event counters as reported in status messages.
#include "core/common/counters.h"

#include <gtest/gtest.h>

namespace sonarfleet {
namespace {

TEST(CountersTest, EmptyCounters) {
  const Counters c;
  EXPECT_EQ(c.Get("anything"), 0);
  EXPECT_EQ(c.Total(), 0);
  EXPECT_TRUE(c.all().empty());
  EXPECT_EQ(c.ToString(), "none");
}

TEST(CountersTest, IncrementGetAndTotal) {
  Counters c;
  c.Increment("bad_status");
  c.Increment("bad_status");
  c.Increment("nan_range", 5);
  c.Increment("decode_failed", 0);  // registers the name with zero
  EXPECT_EQ(c.Get("bad_status"), 2);
  EXPECT_EQ(c.Get("nan_range"), 5);
  EXPECT_EQ(c.Get("decode_failed"), 0);
  EXPECT_EQ(c.Get("other"), 0);
  EXPECT_EQ(c.Total(), 7);
  EXPECT_EQ(c.all().size(), 3u);
  // Get() of an absent name does not create it.
  EXPECT_EQ(c.all().count("other"), 0u);
}

TEST(CountersTest, ToStringIsSortedByName) {
  Counters c;
  c.Increment("zeta", 3);
  c.Increment("alpha");
  c.Increment("mid", 10000000000LL);  // 64-bit counts
  EXPECT_EQ(c.ToString(), "alpha=1 mid=10000000000 zeta=3");
  EXPECT_EQ(c.Total(), 10000000004LL);
}

}  // namespace
}  // namespace sonarfleet

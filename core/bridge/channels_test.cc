#include "core/bridge/channels.h"

#include <gtest/gtest.h>

#include <fstream>
#include <lcm/lcm-cpp.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace sonarfleet::bridge::channels {
namespace {

TEST(IsValidRobotId, AcceptsLettersDigitsAndDash) {
  EXPECT_TRUE(IsValidRobotId("r0"));
  EXPECT_TRUE(IsValidRobotId("R"));
  EXPECT_TRUE(IsValidRobotId("7"));
  EXPECT_TRUE(IsValidRobotId("laser-ref-1"));
  EXPECT_TRUE(IsValidRobotId("-"));
  EXPECT_TRUE(IsValidRobotId("AZaz09-"));
  EXPECT_TRUE(IsValidRobotId(std::string(kMaxRobotIdLength, 'x')));
}

TEST(IsValidRobotId, RejectsEverythingElse) {
  EXPECT_FALSE(IsValidRobotId(""));
  EXPECT_FALSE(IsValidRobotId(std::string(kMaxRobotIdLength + 1, 'x')));
  EXPECT_FALSE(IsValidRobotId("r_0"));  // '_' would make channel parsing ambiguous
  EXPECT_FALSE(IsValidRobotId("r 0"));
  EXPECT_FALSE(IsValidRobotId("r0\n"));
  EXPECT_FALSE(IsValidRobotId("r.0"));
  EXPECT_FALSE(IsValidRobotId("r/0"));
  EXPECT_FALSE(IsValidRobotId("r*"));
  EXPECT_FALSE(IsValidRobotId("r0$"));
  EXPECT_FALSE(IsValidRobotId(std::string("r\0", 2)));
  EXPECT_FALSE(IsValidRobotId("r\xc3\xa9"));  // UTF-8 e-acute
  EXPECT_FALSE(IsValidRobotId("\x80"));
}

TEST(Channels, PerRobotNames) {
  EXPECT_EQ(Odometry("r0"), "ODOM_r0");
  EXPECT_EQ(Sonar("r0"), "SONAR_r0");
  EXPECT_EQ(Laser("r0"), "LASER_r0");
  EXPECT_EQ(GroundTruth("r0"), "GROUND_TRUTH_r0");
  EXPECT_EQ(Drive("r0"), "DRIVE_r0");
  EXPECT_EQ(Status("r0"), "STATUS_r0");
  EXPECT_EQ(Path("r0"), "PATH_r0");
  EXPECT_EQ(Particles("r0"), "PARTICLES_r0");
  EXPECT_EQ(Directive("r0"), "DIRECTIVE_r0");
  EXPECT_EQ(Calibration("r0"), "CALIBRATION_r0");
  EXPECT_EQ(RobotInfo("r0"), "ROBOT_INFO_r0");
  EXPECT_EQ(InitialPose("r0"), "INITIAL_POSE_r0");
  EXPECT_EQ(Sonar("robot-17"), "SONAR_robot-17");
  EXPECT_EQ(RobotChannel(kind::kSonar, "r3"), Sonar("r3"));
}

TEST(Channels, GlobalNames) {
  EXPECT_STREQ(kSimClock, "SIM_CLOCK");
  EXPECT_STREQ(kSimEvent, "SIM_EVENT");
  EXPECT_STREQ(kHeartbeat, "HEARTBEAT");
  EXPECT_STREQ(kMapManifest, "MAP_MANIFEST");
  EXPECT_STREQ(kMapChunk, "MAP_CHUNK");
  EXPECT_STREQ(kMapRequest, "MAP_REQUEST");
  EXPECT_STREQ(kMapUploadManifest, "MAP_UPLOAD_MANIFEST");
  EXPECT_STREQ(kMapUploadChunk, "MAP_UPLOAD_CHUNK");
  EXPECT_STREQ(kMapUploadRequest, "MAP_UPLOAD_REQUEST");
  EXPECT_STREQ(kTaskSubmit, "TASK_SUBMIT");
  EXPECT_STREQ(kTaskCommand, "TASK_COMMAND");
  EXPECT_STREQ(kTaskStatus, "TASK_STATUS");
  EXPECT_STREQ(kCalibrationUpload, "UPLOAD_CALIBRATION");
}

bool IsUpperSnake(const std::string& s) {
  if (s.empty() || s.front() == '_' || s.back() == '_') return false;
  for (char c : s) {
    if (!((c >= 'A' && c <= 'Z') || c == '_')) return false;
  }
  return true;
}

TEST(Channels, NamesAreUniqueUpperSnakeCase) {
  std::set<std::string> seen;
  for (const char* c : kAllGlobal) {
    EXPECT_TRUE(IsUpperSnake(c)) << c;
    EXPECT_TRUE(seen.insert(c).second) << "duplicate " << c;
  }
  for (const char* k : kAllRobotKinds) {
    // Upper snake case also means RobotRegex() needs no escaping.
    EXPECT_TRUE(IsUpperSnake(k)) << k;
    EXPECT_TRUE(seen.insert(k).second) << "duplicate " << k;
  }
}

TEST(RobotIdFromChannel, InvertsEveryKind) {
  for (const char* k : kAllRobotKinds) {
    for (const std::string& id :
         std::vector<std::string>{"r0", "R-12", std::string(kMaxRobotIdLength, '9')}) {
      const auto parsed = RobotIdFromChannel(k, RobotChannel(k, id));
      ASSERT_TRUE(parsed.has_value()) << k << " " << id;
      EXPECT_EQ(*parsed, id);
    }
  }
  EXPECT_EQ(RobotIdFromChannel(kind::kGroundTruth, "GROUND_TRUTH_r0"), "r0");
}

TEST(RobotIdFromChannel, RejectsOtherChannels) {
  const char* k = kind::kSonar;
  EXPECT_EQ(RobotIdFromChannel(k, ""), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONAR"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONAR_"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONARr0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONAR-r0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONAR_r_0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONAR__r0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONAR_r0 "), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "XSONAR_r0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "sonar_r0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "ODOM_r0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel(k, "SONAR_" + std::string(kMaxRobotIdLength + 1, 'x')),
            std::nullopt);
  // A kind that ends another kind's name must not match it ("TRUTH" vs "GROUND_TRUTH").
  EXPECT_EQ(RobotIdFromChannel("TRUTH", "GROUND_TRUTH_r0"), std::nullopt);
  EXPECT_EQ(RobotIdFromChannel("GROUND", "GROUND_TRUTH_r0"), std::nullopt);
}

TEST(RobotIdFromChannel, NoChannelParsesAsTwoThings) {
  for (const char* g : kAllGlobal) {
    for (const char* k : kAllRobotKinds) {
      EXPECT_EQ(RobotIdFromChannel(k, g), std::nullopt) << g << " parses as " << k;
      // Stronger: RobotRegex(k) = "<k>_.*" must not match a global channel either.
      EXPECT_NE(std::string(g).rfind(std::string(k) + "_", 0), 0u)
          << g << " starts with " << k << "_";
    }
  }
  for (const char* a : kAllRobotKinds) {
    for (const char* b : kAllRobotKinds) {
      if (std::string(a) == b) continue;
      EXPECT_EQ(RobotIdFromChannel(b, RobotChannel(a, "r0")), std::nullopt) << a << " vs " << b;
    }
  }
}

TEST(RobotRegex, Text) {
  EXPECT_EQ(RobotRegex(kind::kSonar), "SONAR_.*");
  EXPECT_EQ(RobotRegex(kind::kGroundTruth), "GROUND_TRUTH_.*");
}

// The regex as LCM itself applies it (anchored), through the in-process provider.
TEST(RobotRegex, SelectsOneKindOfEveryRobotInLcm) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  std::vector<std::string> received;
  auto* sub = lcm.subscribeFunction(
      RobotRegex(kind::kSonar),
      +[](const lcm::ReceiveBuffer*, const std::string& channel, std::vector<std::string>* out) {
        out->push_back(channel);
      },
      &received);
  ASSERT_NE(sub, nullptr);
  const char byte = 0;
  for (const std::string& c : {Sonar("r0"), Sonar("r12"), Status("r0"), std::string("XSONAR_r0"),
                               std::string("SONAR"), Sonar("r0") + "x"}) {
    ASSERT_EQ(lcm.publish(c, &byte, 1), 0) << c;
  }
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(received, (std::vector<std::string>{"SONAR_r0", "SONAR_r12", "SONAR_r0x"}));
  lcm.unsubscribe(sub);
}

TEST(Readme, ListsEveryChannel) {
  const std::string path = std::string(SONARFLEET_SOURCE_DIR) + "/lcmtypes/README.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot read " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string readme = ss.str();
  for (const char* g : kAllGlobal) {
    EXPECT_NE(readme.find("| `" + std::string(g) + "`"), std::string::npos)
        << path << " has no channel table row for " << g;
  }
  for (const char* k : kAllRobotKinds) {
    EXPECT_NE(readme.find("| `" + std::string(k) + "_<robot_id>`"), std::string::npos)
        << path << " has no channel table row for " << k << "_<robot_id>";
  }
}

}  // namespace
}  // namespace sonarfleet::bridge::channels

// fleet-render LOG --world FILE|NAME --out PNG [--plots PNG] [--json]
// Draws a recorded run: the world's map, every robot's true and estimated trajectory, where
// its sonar echoes came from, where it reached goals, and its collisions. --plots also draws, over time, each robot's
// localization error (STATUS vs GROUND_TRUTH), its sonar no-echo rate and a timeline of
// navigation and task states with goals and collisions; --json ends with one JSON line
// of the plotted figures per robot.
#include <cstdio>
#include <lcm/lcm-cpp.hpp>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sonarfleet/ground_truth_t.hpp>
#include <sonarfleet/robot_status_t.hpp>
#include <sonarfleet/sim_event_t.hpp>
#include <sonarfleet/sonar_scan_t.hpp>
#include <sonarfleet/task_status_t.hpp>

#include "core/bridge/channels.h"
#include "core/bridge/sensor_conversions.h"
#include "core/common/counters.h"
#include "core/common/flags.h"
#include "core/viz/run_plots.h"
#include "core/viz/run_render.h"
#include "sim/engine/world.h"

using namespace sonarfleet;
namespace ch = bridge::channels;

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help", "json"});
  if (flags.Has("help") || flags.positional().size() != 1) {
    std::fprintf(stderr, "usage: fleet-render LOG --world FILE|NAME --out PNG [--plots PNG] [--json] [--robots-dir DIR]\n");
    return flags.Has("help") ? 0 : 2;
  }
  const std::string log_path = flags.positional()[0];
  const std::string world_arg = flags.String("world", "classroom");
  const std::string out_path = flags.String("out", "run.png");
  const std::string robots_dir = flags.String("robots-dir", sim::DefaultRobotsDir());
  const std::string plots_path = flags.String("plots", "");
  const bool json = flags.Bool("json");
  if (const std::string e = flags.Errors(); !e.empty()) {
    std::fprintf(stderr, "fleet-render: %s\n", e.c_str());
    return 2;
  }
  auto world = sim::LoadWorld(sim::ResolveWorldPath(world_arg), {robots_dir});
  if (!world) {
    std::fprintf(stderr, "fleet-render: %s\n", world.error().c_str());
    return 1;
  }
  lcm::LogFile log(log_path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "fleet-render: %s: cannot open LCM log\n", log_path.c_str());
    return 1;
  }

  std::map<std::string, size_t> index;
  std::vector<viz::RenderRobot> robots;
  std::vector<geometry::Pose2> last_pose;
  std::vector<bool> have_pose;
  std::vector<int> last_nav;  // per robot, the previous STATUS navigation state
  // Goals the agent reported reached while it was truly more than this from where it
  // believed it was (a wrongly localized robot "arrives" elsewhere), by robot id.
  constexpr double kGoalElsewhereM = 0.5;
  std::map<std::string, int> goals_elsewhere;
  for (const auto& r : world->robots) {
    index[r.id] = robots.size();
    viz::RenderRobot rr;
    rr.id = r.id;
    rr.radius_m = r.truth.radius_m;
    robots.push_back(rr);
    last_pose.emplace_back();
    have_pose.push_back(false);
    last_nav.push_back(0);
  }
  Counters bad;
  int64_t events = 0;
  viz::RunTimelineBuilder timeline({});
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++events;
    const std::string channel = ev->channel;
    if (auto id = ch::RobotIdFromChannel(ch::kind::kGroundTruth, channel)) {
      ground_truth_t msg;
      auto it = index.find(*id);
      if (it == index.end()) continue;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) {
        bad.Increment("ground_truth");
        continue;
      }
      const size_t i = it->second;
      last_pose[i] = bridge::FromLcm(msg.pose);
      have_pose[i] = true;
      timeline.OnTruth(*id, msg.utime, last_pose[i]);
      auto& t = robots[i].trajectory;
      if (t.empty() || (t.back().translation() - last_pose[i].translation()).norm() > 0.02) t.push_back(last_pose[i]);
    } else if (auto sid = ch::RobotIdFromChannel(ch::kind::kSonar, channel)) {
      auto it = index.find(*sid);
      if (it == index.end() || !have_pose[it->second]) continue;
      sonar_scan_t msg;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) {
        bad.Increment("sonar");
        continue;
      }
      const size_t i = it->second;
      int no_echo = 0;
      for (const auto& r : msg.readings) no_echo += r.status == sonar_reading_t::SONAR_NO_ECHO;
      timeline.OnSonar(*sid, msg.utime, static_cast<int>(msg.readings.size()), no_echo);
      const auto& mounts = world->robots[i].truth.sonar.mounts;
      for (const auto& r : msg.readings) {
        if (r.status != sonar_reading_t::SONAR_VALID) continue;
        for (const auto& m : mounts) {
          if (m.index != r.index) continue;
          robots[i].echoes.push_back(last_pose[i] * m.pose * Eigen::Vector2d(r.range_m, 0.0));
        }
      }
    } else if (auto rid = ch::RobotIdFromChannel(ch::kind::kStatus, channel)) {
      auto it = index.find(*rid);
      robot_status_t msg;
      if (it == index.end()) continue;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) {
        bad.Increment("status");
        continue;
      }
      auto& parts = robots[it->second].estimated;
      const bool localized = msg.localization_state == robot_status_t::LOC_LOCALIZED;
      const Eigen::Vector2d p(msg.pose.x_m, msg.pose.y_m);
      timeline.OnStatus(*rid, msg.utime, p, localized, msg.navigation_state);
      const size_t ri = it->second;
      if (msg.navigation_state == robot_status_t::NAV_ARRIVED && last_nav[ri] != robot_status_t::NAV_ARRIVED) {
        robots[ri].goals.push_back(have_pose[ri] ? last_pose[ri].translation() : p);  // where it truly was
        if (have_pose[ri] && (last_pose[ri].translation() - p).norm() > kGoalElsewhereM) ++goals_elsewhere[*rid];
      }
      last_nav[ri] = msg.navigation_state;
      if (!localized) {
        if (!parts.empty() && !parts.back().empty()) parts.emplace_back();
        continue;
      }
      if (parts.empty()) parts.emplace_back();
      if (!parts.back().empty() && (parts.back().back() - p).norm() > 1.0) parts.emplace_back();  // a jump
      parts.back().push_back(p);
    } else if (channel == ch::kSimEvent) {
      sim_event_t msg;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) {
        bad.Increment("sim_event");
        continue;
      }
      auto it = index.find(msg.robot_id);
      if (it != index.end() && (msg.type == sim_event_t::EVENT_COLLISION_WALL ||
                                msg.type == sim_event_t::EVENT_COLLISION_ROBOT)) {
        robots[it->second].collisions.push_back(bridge::FromLcm(msg.pose).translation());
        timeline.OnCollision(msg.robot_id, msg.utime);
      }
    } else if (channel == ch::kTaskStatus) {
      task_status_t msg;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) {
        bad.Increment("task_status");
        continue;
      }
      timeline.OnTask(msg.task_id, msg.utime, msg.state);
    }
  }
  viz::RenderInput input;
  input.map = &world->map;
  input.glass = world->glass;
  input.tables = world->tables;
  // Robots the log never mentions are left out of the picture.
  for (auto& r : robots)
    if (!r.trajectory.empty()) input.robots.push_back(std::move(r));
  input.title = "sonarfleet: world '" + world->name + "', " + std::to_string(input.robots.size()) +
                " robots, log " + log_path.substr(log_path.find_last_of('/') + 1);
  const cv::Mat img = viz::RenderRun(input);
  if (!cv::imwrite(out_path, img)) {
    std::fprintf(stderr, "fleet-render: %s: cannot write image\n", out_path.c_str());
    return 1;
  }
  const viz::RunTimeline tl = timeline.Build();
  if (!plots_path.empty()) {
    viz::PlotOptions po;
    po.title = "sonarfleet: " + log_path.substr(log_path.find_last_of('/') + 1) + ", " +
               std::to_string(tl.robots.size()) + " robots, " + std::to_string(static_cast<int>(tl.duration_s)) + " s";
    if (!cv::imwrite(plots_path, viz::RenderPlots(tl, po))) {
      std::fprintf(stderr, "fleet-render: %s: cannot write image\n", plots_path.c_str());
      return 1;
    }
  }
  size_t echoes = 0, collisions = 0;
  for (const auto& r : input.robots) {
    echoes += r.echoes.size();
    collisions += r.collisions.size();
  }
  std::fprintf(stderr, "fleet-render: %lld events, %zu robots, %zu echoes, %zu collisions, undecodable: %s\n",
               static_cast<long long>(events), input.robots.size(), echoes, collisions, bad.ToString().c_str());
  if (json) {
    std::string j = "{\"duration_s\": " + std::to_string(tl.duration_s) + ", \"undecodable\": " +
                    std::to_string(bad.Total()) + ", \"off_clock_events\": " + std::to_string(tl.off_clock_events) +
                    ", \"robots\": {";
    for (size_t i = 0; i < tl.robots.size(); ++i) {
      const auto& r = tl.robots[i];
      char b[480];
      std::snprintf(b, sizeof b,
                    "%s\"%s\": {\"mean_error_localized_m\": %.4f, \"max_error_localized_m\": %.4f, "
                    "\"rmse_localized_m\": %.4f, \"rmse_right_place_m\": %.4f, \"wrong_place_fraction\": %.4f, "
                    "\"localized_fraction\": %.4f, \"no_echo_rate\": %.4f, \"goals\": %d, "
                    "\"goals_elsewhere\": %d, \"collisions\": %d}",
                    i ? ", " : "", r.id.c_str(), r.mean_error_localized_m, r.max_error_localized_m, r.rmse_localized_m,
                    r.rmse_right_place_m, r.wrong_place_fraction,
                    r.localized_fraction, r.no_echo_rate, r.goals, goals_elsewhere[r.id], r.collisions);
      j += b;
    }
    std::printf("%s}}\n", j.c_str());
  }
  return 0;
}

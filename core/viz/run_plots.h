#pragma once
// Plots of a run over time, where people would rather look than read: each robot's
// localization error (estimate vs ground truth), its sonar no-echo rate, and a timeline of
// navigation and task states with goals reached and collisions. Pure: the caller feeds
// messages already decoded (times in us on one clock, e.g. sim time) and writes the image.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/pose2.h"

namespace sonarfleet::viz {

struct RunTimelineOptions {
  double sonar_bin_s = 1.0;         // no-echo rate is counted in bins this long
  double max_truth_age_s = 0.1;     // a status is compared with a truth at most this much older
  double right_place_m = 1.0;       // a localized estimate this close to the truth tracks the robot; further: the wrong place
};

// A lane of the timeline: a state that changes over time, plus instants worth marking.
struct TimelineLane {
  std::string label;
  bool is_task = false;                          // states are task_status_t TASK_*; else robot_status_t NAV_*
  std::vector<std::pair<double, int>> changes;   // (t_s, state), t increasing, consecutive states differ
  std::vector<double> goals_s;                   // navigation reached its goal (NAV_ARRIVED)
  std::vector<double> collisions_s;
};

struct RobotSeries {
  std::string id;
  struct ErrorSample {
    double t_s;
    double error_m;
    bool localized;
  };
  std::vector<ErrorSample> errors;
  std::vector<int> sonar_readings;  // per bin of RunTimelineOptions::sonar_bin_s
  std::vector<int> sonar_no_echo;
  // Summary.
  double mean_error_localized_m = 0.0;  // over samples with localized, 0 if none
  double max_error_localized_m = 0.0;
  double rmse_localized_m = 0.0;  // root mean square over the same samples
  // Localized samples within right_place_m (tracking accuracy) and the share of them beyond it.
  double rmse_right_place_m = 0.0;
  double wrong_place_fraction = 0.0;
  double localized_fraction = 0.0;      // of status messages
  double no_echo_rate = 0.0;            // over all readings
  int collisions = 0;
  int goals = 0;
};

struct RunTimeline {
  double duration_s = 0.0;
  double sonar_bin_s = 1.0;
  std::vector<RobotSeries> robots;  // by id
  std::vector<TimelineLane> lanes;  // one per robot (navigation), then one per task
  // Events stamped off the simulator's clock, left out: processes that start before the
  // simulator stamp their first messages with wall time until they hear SIM_CLOCK.
  int off_clock_events = 0;
};

class RunTimelineBuilder {
 public:
  explicit RunTimelineBuilder(const RunTimelineOptions& options) : options_(options) {}
  void OnTruth(const std::string& robot, int64_t utime, const geometry::Pose2& pose);
  void OnStatus(const std::string& robot, int64_t utime, const Eigen::Vector2d& estimate, bool localized,
                int navigation_state);
  void OnSonar(const std::string& robot, int64_t utime, int readings, int no_echo);
  void OnCollision(const std::string& robot, int64_t utime);
  void OnTask(const std::string& task_id, int64_t utime, int state);
  // Times are seconds since the earliest utime given to any On*(). With ground truth (a
  // simulated run), only the events within a second of the truth's time span count: the
  // others are left out (RunTimeline::off_clock_events).
  RunTimeline Build() const;

 private:
  struct Robot {
    bool have_truth = false;
    int64_t truth_utime = 0;
    Eigen::Vector2d truth = Eigen::Vector2d::Zero();
    std::vector<std::pair<int64_t, std::pair<double, bool>>> errors;  // utime, (error, localized)
    int64_t statuses = 0, localized = 0;
    std::vector<std::pair<int64_t, int>> nav;  // utime, state
    std::vector<std::pair<int64_t, std::pair<int, int>>> sonar;  // utime, (readings, no echo)
    std::vector<int64_t> collisions;
  };
  void See(int64_t utime);
  RunTimelineOptions options_;
  std::map<std::string, Robot> robots_;
  std::map<std::string, std::vector<std::pair<int64_t, int>>> tasks_;
  bool any_ = false;
  int64_t first_ = 0, last_ = 0;
  bool any_truth_ = false;
  int64_t truth_first_ = 0, truth_last_ = 0;
};

struct PlotOptions {
  int width_px = 1200;
  int panel_height_px = 220;
  int lane_height_px = 22;
  std::string title;
};

// Where RenderPlots drew each panel's plotting area (for tests and captions).
struct PlotLayout {
  cv::Rect error_panel, no_echo_panel, timeline_panel;
  double error_max_m = 1.0;  // top of the error axis
  double t_max_s = 1.0;
  // Pixel x of time t_s, pixel y of value v in a panel whose axis top is vmax.
  int X(double t_s) const;
  int Y(const cv::Rect& panel, double v, double vmax) const;
};

// BGR image of the three panels; layout (if given) says where they are.
cv::Mat RenderPlots(const RunTimeline& timeline, const PlotOptions& options = {}, PlotLayout* layout = nullptr);

// The colour of navigation state s (robot_status_t NAV_*) or task state (TASK_*) in the timeline.
cv::Scalar StateColor(int state, bool is_task);

}  // namespace sonarfleet::viz

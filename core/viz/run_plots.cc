#include "core/viz/run_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/viz/run_render.h"

namespace sonarfleet::viz {
namespace {

// robot_status_t NAV_* and task_status_t TASK_* values (core does not include the LCM types;
// lcm_fingerprint_test pins the types, and these values are part of their meaning).
constexpr int kNavArrived = 9;
const char* const kNavNames[] = {"?", "idle", "planning", "following", "avoiding", "waiting",
                                 "stuck", "paused", "stopped", "arrived"};
const char* const kTaskNames[] = {"?", "queued", "assigned", "active", "paused", "succeeded", "failed",
                                  "canceled", "rejected"};

double Seconds(int64_t utime, int64_t first) { return (utime - first) * 1e-6; }

constexpr double kMaxSonarBins = 20000.0;

}  // namespace

void RunTimelineBuilder::See(int64_t utime) {
  if (!any_ || utime < first_) first_ = utime;
  if (!any_ || utime > last_) last_ = utime;
  any_ = true;
}

void RunTimelineBuilder::OnTruth(const std::string& robot, int64_t utime, const geometry::Pose2& pose) {
  See(utime);
  if (!any_truth_ || utime < truth_first_) truth_first_ = utime;
  if (!any_truth_ || utime > truth_last_) truth_last_ = utime;
  any_truth_ = true;
  Robot& r = robots_[robot];
  r.have_truth = true;
  r.truth_utime = utime;
  r.truth = pose.translation();
}

void RunTimelineBuilder::OnStatus(const std::string& robot, int64_t utime, const Eigen::Vector2d& estimate,
                                  bool localized, int navigation_state) {
  See(utime);
  Robot& r = robots_[robot];
  ++r.statuses;
  r.localized += localized;
  if (r.nav.empty() || r.nav.back().second != navigation_state) r.nav.emplace_back(utime, navigation_state);
  const double age_s = (utime - r.truth_utime) * 1e-6;
  if (r.have_truth && age_s >= 0 && age_s <= options_.max_truth_age_s && estimate.allFinite())
    r.errors.push_back({utime, {(estimate - r.truth).norm(), localized}});
}

void RunTimelineBuilder::OnSonar(const std::string& robot, int64_t utime, int readings, int no_echo) {
  See(utime);
  robots_[robot].sonar.push_back({utime, {readings, no_echo}});
}

void RunTimelineBuilder::OnCollision(const std::string& robot, int64_t utime) {
  See(utime);
  robots_[robot].collisions.push_back(utime);
}

void RunTimelineBuilder::OnTask(const std::string& task_id, int64_t utime, int state) {
  See(utime);
  auto& changes = tasks_[task_id];
  if (changes.empty() || changes.back().second != state) changes.emplace_back(utime, state);
}

RunTimeline RunTimelineBuilder::Build() const {
  RunTimeline out;
  // With truth, the run is the truth's time span and what lies within a second of it.
  constexpr int64_t kSlackUs = 1'000'000;
  auto on_clock = [&](int64_t utime) {
    return !any_truth_ || (utime >= truth_first_ - kSlackUs && utime <= truth_last_ + kSlackUs);
  };
  int64_t t0 = any_truth_ ? truth_first_ : first_;
  int64_t t1 = any_truth_ ? truth_last_ : last_;
  auto extend = [&](int64_t utime) {
    if (!any_truth_ || !on_clock(utime)) return;
    t0 = std::min(t0, utime);
    t1 = std::max(t1, utime);
  };
  for (const auto& [id, r] : robots_) {
    for (const auto& e : r.errors) extend(e.first);
    for (const auto& e : r.sonar) extend(e.first);
    for (const auto& e : r.nav) extend(e.first);
    for (int64_t u : r.collisions) extend(u);
  }
  for (const auto& [task, changes] : tasks_)
    for (const auto& c : changes) extend(c.first);
  auto off_clock = [&](int64_t utime) {
    const bool off = !on_clock(utime);
    out.off_clock_events += off;
    return off;
  };
  out.duration_s = any_ ? Seconds(t1, t0) : 0.0;
  // Bounded whatever the timestamps say: a log that mixes wall-clock and sim-time stamps
  // spans decades, and 1 s bins over that are gigabytes.
  out.sonar_bin_s = std::max(options_.sonar_bin_s, out.duration_s / kMaxSonarBins);
  const int bins = std::clamp(static_cast<int>(std::ceil(out.duration_s / out.sonar_bin_s + 1e-9)), 1,
                              static_cast<int>(kMaxSonarBins));
  for (const auto& [id, r] : robots_) {
    RobotSeries s;
    s.id = id;
    double sum = 0, sum_sq = 0, right_sq = 0;
    int n = 0, right = 0;
    for (const auto& [utime, e] : r.errors) {
      if (off_clock(utime)) continue;
      s.errors.push_back({Seconds(utime, t0), e.first, e.second});
      if (!e.second) continue;
      sum += e.first;
      sum_sq += e.first * e.first;
      ++n;
      if (e.first < options_.right_place_m) {
        right_sq += e.first * e.first;
        ++right;
      }
      s.max_error_localized_m = std::max(s.max_error_localized_m, e.first);
    }
    s.mean_error_localized_m = n > 0 ? sum / n : 0.0;
    s.rmse_localized_m = n > 0 ? std::sqrt(sum_sq / n) : 0.0;
    s.rmse_right_place_m = right > 0 ? std::sqrt(right_sq / right) : 0.0;
    s.wrong_place_fraction = n > 0 ? 1.0 - static_cast<double>(right) / n : 0.0;
    s.localized_fraction = r.statuses > 0 ? static_cast<double>(r.localized) / r.statuses : 0.0;
    s.sonar_readings.assign(bins, 0);
    s.sonar_no_echo.assign(bins, 0);
    int64_t readings = 0, no_echo = 0;
    for (const auto& [utime, c] : r.sonar) {
      if (off_clock(utime)) continue;
      const int b = std::min(bins - 1, static_cast<int>(Seconds(utime, t0) / out.sonar_bin_s));
      s.sonar_readings[b] += c.first;
      s.sonar_no_echo[b] += c.second;
      readings += c.first;
      no_echo += c.second;
    }
    s.no_echo_rate = readings > 0 ? static_cast<double>(no_echo) / readings : 0.0;
    s.collisions = static_cast<int>(r.collisions.size());
    TimelineLane lane;
    lane.label = id;
    for (const auto& [utime, state] : r.nav) {
      if (off_clock(utime)) continue;
      lane.changes.emplace_back(Seconds(utime, t0), state);
      if (state == kNavArrived) lane.goals_s.push_back(Seconds(utime, t0));
    }
    for (int64_t u : r.collisions)
      if (!off_clock(u)) lane.collisions_s.push_back(Seconds(u, t0));
    s.goals = static_cast<int>(lane.goals_s.size());
    out.robots.push_back(std::move(s));
    out.lanes.push_back(std::move(lane));
  }
  for (const auto& [task, changes] : tasks_) {
    TimelineLane lane;
    lane.label = "task " + task;
    lane.is_task = true;
    for (const auto& [utime, state] : changes)
      if (!off_clock(utime)) lane.changes.emplace_back(Seconds(utime, t0), state);
    out.lanes.push_back(std::move(lane));
  }
  return out;
}

int PlotLayout::X(double t_s) const {
  return error_panel.x + static_cast<int>(std::lround(std::clamp(t_s / t_max_s, 0.0, 1.0) * error_panel.width));
}

int PlotLayout::Y(const cv::Rect& panel, double v, double vmax) const {
  return panel.y + panel.height - static_cast<int>(std::lround(std::clamp(v / vmax, 0.0, 1.0) * panel.height));
}

cv::Scalar StateColor(int state, bool is_task) {
  if (is_task) {
    static const cv::Scalar kTask[] = {{200, 200, 200}, {210, 210, 160}, {230, 190, 120}, {220, 140, 40},
                                       {170, 170, 170}, {90, 180, 60},   {60, 60, 220},   {140, 140, 140},
                                       {40, 40, 160}};
    return state >= 0 && state <= 8 ? kTask[state] : cv::Scalar(200, 200, 200);
  }
  static const cv::Scalar kNav[] = {{200, 200, 200}, {225, 225, 225}, {240, 200, 140}, {200, 150, 60},
                                    {60, 170, 240},  {200, 160, 200}, {50, 50, 220},   {170, 170, 170},
                                    {90, 90, 90},    {90, 190, 90}};
  return state >= 0 && state <= 9 ? kNav[state] : cv::Scalar(200, 200, 200);
}

namespace {

void Text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.45, cv::Scalar c = {40, 40, 40}) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Time between axis ticks: 1-2-5 steps, at most about 12 ticks over the run.
double TickStep(double t_max_s) {
  double step = 1.0;
  while (t_max_s / step > 12.0) {
    const double m = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    step *= m < 1.5 ? 2.0 : m < 3.0 ? 2.5 : 2.0;
  }
  return step;
}

// Axis box with horizontal grid lines at vmax/4 steps and time ticks.
void Axes(cv::Mat& img, const PlotLayout& l, const cv::Rect& r, double vmax, const char* fmt, const std::string& title) {
  cv::rectangle(img, r, cv::Scalar(120, 120, 120), 1);
  for (int k = 0; k <= 4; ++k) {
    const double v = vmax * k / 4;
    const int y = l.Y(r, v, vmax);
    if (k > 0 && k < 4) cv::line(img, {r.x, y}, {r.x + r.width, y}, cv::Scalar(225, 225, 225), 1);
    Text(img, Fmt(fmt, v), {r.x - 52, y + 4}, 0.4);
  }
  const double step = TickStep(l.t_max_s);
  for (double t = 0; t <= l.t_max_s + 1e-9; t += step) {
    const int x = l.X(t);
    cv::line(img, {x, r.y + r.height}, {x, r.y + r.height + 4}, cv::Scalar(120, 120, 120), 1);
    Text(img, Fmt("%.0f", t), {x - 8, r.y + r.height + 16}, 0.38);
  }
  Text(img, title, {r.x, r.y - 8}, 0.5, {0, 0, 0});
}

}  // namespace

cv::Mat RenderPlots(const RunTimeline& tl, const PlotOptions& options, PlotLayout* layout_out) {
  PlotLayout l;
  const int left = 70, right = 170, top = 40, gap = 50;
  const int w = std::max(400, options.width_px);
  const int pw = w - left - right;
  const int lanes_h = std::max(1, static_cast<int>(tl.lanes.size())) * options.lane_height_px;
  l.error_panel = cv::Rect(left, top + 25, pw, options.panel_height_px);
  l.no_echo_panel = cv::Rect(left, l.error_panel.br().y + gap, pw, options.panel_height_px);
  l.timeline_panel = cv::Rect(left, l.no_echo_panel.br().y + gap, pw, lanes_h);
  const int h = l.timeline_panel.br().y + 60;
  l.t_max_s = std::max(1.0, tl.duration_s);
  double emax = 0.0;
  for (const auto& r : tl.robots)
    for (const auto& e : r.errors) emax = std::max(emax, e.error_m);
  // Round the axis up to 0.25 / 0.5 / 1 / 2 / 5 ... m so the grid reads well.
  const double steps[] = {0.25, 0.5, 1, 2, 5, 10, 20, 50, 100};
  l.error_max_m = steps[8];
  for (double s : steps)
    if (emax <= s) {
      l.error_max_m = s;
      break;
    }
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  Text(img, options.title, {10, 22}, 0.6, {0, 0, 0});

  Axes(img, l, l.error_panel, l.error_max_m, "%.2f m", "localization error |estimate - truth| (thick: localized)");
  Axes(img, l, l.no_echo_panel, 1.0, "%.2f", Fmt("sonar no-echo rate per %.1f s", tl.sonar_bin_s));
  for (size_t i = 0; i < tl.robots.size(); ++i) {
    const auto& r = tl.robots[i];
    const cv::Scalar c = RobotColor(static_cast<int>(i));
    for (size_t k = 1; k < r.errors.size(); ++k) {
      const auto& a = r.errors[k - 1];
      const auto& b = r.errors[k];
      const cv::Point pa(l.X(a.t_s), l.Y(l.error_panel, a.error_m, l.error_max_m));
      const cv::Point pb(l.X(b.t_s), l.Y(l.error_panel, b.error_m, l.error_max_m));
      cv::line(img, pa, pb, c, a.localized && b.localized ? 2 : 1, cv::LINE_AA);
    }
    std::vector<cv::Point> pts;
    for (size_t b = 0; b < r.sonar_readings.size(); ++b) {
      if (r.sonar_readings[b] == 0) continue;
      const double rate = static_cast<double>(r.sonar_no_echo[b]) / r.sonar_readings[b];
      pts.emplace_back(l.X(std::min(tl.duration_s, (b + 0.5) * tl.sonar_bin_s)),
                       l.Y(l.no_echo_panel, rate, 1.0));
    }
    if (pts.size() > 1) cv::polylines(img, pts, false, c, 2, cv::LINE_AA);
    for (const auto& p : pts) cv::circle(img, p, 2, c, cv::FILLED, cv::LINE_AA);
    // Key with the summary numbers.
    const int ky = l.error_panel.y + 14 + static_cast<int>(i) * 48;
    cv::rectangle(img, cv::Rect(w - right + 10, ky - 10, 12, 12), c, cv::FILLED);
    Text(img, r.id, {w - right + 28, ky}, 0.45, {0, 0, 0});
    Text(img, Fmt("mean err %.2f m", r.mean_error_localized_m), {w - right + 28, ky + 15}, 0.38);
    Text(img, Fmt("no echo %.1f %%", 100 * r.no_echo_rate), {w - right + 28, ky + 29}, 0.38);
  }

  const cv::Rect& tr = l.timeline_panel;
  Text(img, "timeline: navigation state per robot, task state per task; green: goal reached, red: collision",
       {tr.x, tr.y - 8}, 0.5, {0, 0, 0});
  for (size_t i = 0; i < tl.lanes.size(); ++i) {
    const auto& lane = tl.lanes[i];
    const int y0 = tr.y + static_cast<int>(i) * options.lane_height_px;
    const int lh = options.lane_height_px - 4;
    for (size_t k = 0; k < lane.changes.size(); ++k) {
      const double t0 = lane.changes[k].first;
      const double t1 = k + 1 < lane.changes.size() ? lane.changes[k + 1].first : tl.duration_s;
      const int x0 = l.X(t0), x1 = std::max(l.X(t1), x0 + 1);
      cv::rectangle(img, cv::Rect(x0, y0 + 2, x1 - x0, lh), StateColor(lane.changes[k].second, lane.is_task),
                    cv::FILLED);
      const int s = lane.changes[k].second;
      const char* name = lane.is_task ? (s >= 0 && s <= 8 ? kTaskNames[s] : "?") : (s >= 0 && s <= 9 ? kNavNames[s] : "?");
      if (x1 - x0 > 60) Text(img, name, {x0 + 3, y0 + lh - 3}, 0.36, {30, 30, 30});
    }
    for (double t : lane.goals_s)
      cv::drawMarker(img, {l.X(t), y0 + 2 + lh / 2}, cv::Scalar(0, 150, 0), cv::MARKER_DIAMOND, 12, 2);
    for (double t : lane.collisions_s)
      cv::drawMarker(img, {l.X(t), y0 + 2 + lh / 2}, cv::Scalar(0, 0, 230), cv::MARKER_TILTED_CROSS, 12, 2);
    Text(img, lane.label, {4, y0 + lh - 2}, 0.4, {0, 0, 0});
  }
  cv::rectangle(img, tr, cv::Scalar(120, 120, 120), 1);
  for (double t = 0; t <= l.t_max_s + 1e-9; t += TickStep(l.t_max_s))
    Text(img, Fmt("%.0f", t), {l.X(t) - 8, tr.br().y + 16}, 0.38);
  Text(img, "time [s]", {tr.x + tr.width / 2 - 20, tr.br().y + 34}, 0.45);
  if (layout_out) *layout_out = l;
  return img;
}

}  // namespace sonarfleet::viz

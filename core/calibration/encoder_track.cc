#include "core/calibration/encoder_track.h"

#include <algorithm>
#include <cmath>

namespace sonarfleet::calibration {

namespace {

// Index of the first element with utime >= t.
template <typename T>
size_t LowerBound(const std::vector<T>& v, int64_t t) {
  return std::lower_bound(v.begin(), v.end(), t, [](const T& e, int64_t u) { return e.utime < u; }) - v.begin();
}

}  // namespace

std::vector<geometry::StampedPose> IntegrateEncoders(const std::vector<EncoderSample>& samples,
                                         const kinematics::DiffDriveParams& params) {
  std::vector<geometry::StampedPose> out;
  out.reserve(samples.size());
  const double rad_per_tick = 2.0 * M_PI / params.ticks_per_revolution;
  geometry::Pose2 pose;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (i > 0) {
      const double dl = (samples[i].left_ticks - samples[i - 1].left_ticks) * rad_per_tick;
      const double dr = (samples[i].right_ticks - samples[i - 1].right_ticks) * rad_per_tick;
      pose = kinematics::IntegrateWheels(pose, params, dl, dr);
    }
    out.push_back({samples[i].utime, pose});
  }
  return out;
}

std::optional<geometry::Pose2> InterpolatePose(const std::vector<geometry::StampedPose>& track, int64_t utime,
                                               int64_t max_gap_us) {
  const size_t i = LowerBound(track, utime);
  if (i == track.size()) return std::nullopt;
  if (track[i].utime == utime) return track[i].pose;
  if (i == 0) return std::nullopt;
  const geometry::StampedPose& a = track[i - 1];
  const geometry::StampedPose& b = track[i];
  if (b.utime - a.utime > max_gap_us) return std::nullopt;
  return geometry::Interpolate(a.pose, b.pose, double(utime - a.utime) / double(b.utime - a.utime));
}

std::optional<Eigen::Vector2d> InterpolateTicks(const std::vector<EncoderSample>& samples, int64_t utime,
                                                int64_t max_gap_us) {
  const size_t i = LowerBound(samples, utime);
  if (i == samples.size()) return std::nullopt;
  const EncoderSample& b = samples[i];
  if (b.utime == utime) return Eigen::Vector2d(b.left_ticks, b.right_ticks);
  if (i == 0) return std::nullopt;
  const EncoderSample& a = samples[i - 1];
  if (b.utime - a.utime > max_gap_us) return std::nullopt;
  const double f = double(utime - a.utime) / double(b.utime - a.utime);
  return Eigen::Vector2d(a.left_ticks + f * (b.left_ticks - a.left_ticks),
                         a.right_ticks + f * (b.right_ticks - a.right_ticks));
}

}  // namespace sonarfleet::calibration

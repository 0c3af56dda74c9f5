#include "core/io/reference_trajectory_io.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "core/common/split.h"

namespace sonarfleet::io {

Result<std::vector<calibration::TimedPose>> LoadReferenceTrajectory(const std::string& path) {
  using R = Result<std::vector<calibration::TimedPose>>;
  std::ifstream in(path);
  if (!in) return R::Failure(path + ": cannot open trajectory");
  std::vector<calibration::TimedPose> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::vector<std::string> tok = SplitWhitespace(line.substr(0, line.find('#')));
    if (tok.empty()) continue;
    const std::string where = path + ":" + std::to_string(n) + ": ";
    if (tok.size() != 4) {
      return R::Failure(where + "expected 4 numbers 'timestamp_s x_m y_m theta_rad', got " +
                        std::to_string(tok.size()) + " fields");
    }
    double v[4];
    for (int i = 0; i < 4; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(tok[i].c_str(), &end);
      if (end == tok[i].c_str() || *end != '\0' || !std::isfinite(v[i])) {
        return R::Failure(where + "'" + tok[i] + "' is not a finite number");
      }
    }
    const auto utime = static_cast<int64_t>(std::llround(v[0] * 1e6));
    if (!out.empty() && utime <= out.back().utime) return R::Failure(where + "timestamp does not increase");
    out.push_back({utime, geometry::Pose2(v[1], v[2], geometry::NormalizeAngle(v[3]))});
  }
  if (out.empty()) return R::Failure(path + ": no poses");
  return out;
}

Status SaveReferenceTrajectory(const std::string& path, const std::vector<calibration::TimedPose>& poses,
                               const std::string& comment) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::Failure(path + ": cannot write trajectory");
  std::fprintf(f, "# timestamp_s x_m y_m theta_rad  (%s)\n", comment.c_str());
  for (const auto& p : poses) {
    std::fprintf(f, "%.6f %.5f %.5f %.6f\n", p.utime * 1e-6, p.pose.x, p.pose.y, p.pose.theta);
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) return Status::Failure(path + ": write failed");
  return OkStatus();
}

}  // namespace sonarfleet::io

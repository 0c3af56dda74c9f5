#include "core/io/trajectory_io.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/common/split.h"
#include "core/io/number_text.h"

namespace sonarfleet::io {

Result<std::vector<geometry::StampedPose>> ParseTrajectory(const std::string& text, const std::string& source) {
  using R = Result<std::vector<geometry::StampedPose>>;
  std::vector<geometry::StampedPose> poses;
  std::istringstream in(text);
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const auto tokens = SplitWhitespace(line);
    if (tokens.empty()) continue;
    if (tokens.size() < 4 || tokens.size() > 5)
      return R::Failure(where + "expected `timestamp_s x_m y_m theta_rad [localized]`, got " +
                        std::to_string(tokens.size()) + " columns");
    double v[5] = {0, 0, 0, 0, 0};
    static const char* kNames[] = {"timestamp", "x", "y", "theta", "localized"};
    for (size_t k = 0; k < tokens.size(); ++k) {
      if (!ParseWholeDouble(tokens[k], &v[k])) return R::Failure(where + kNames[k] + " '" + tokens[k] + "' is not a number");
      if (!std::isfinite(v[k])) return R::Failure(where + kNames[k] + " is not finite");
    }
    if (v[0] < 0 || v[0] > 9.2e12) return R::Failure(where + "timestamp " + tokens[0] + " s is out of range");
    geometry::StampedPose p;
    p.utime = std::llround(v[0] * 1e6);
    p.pose = {v[1], v[2], geometry::NormalizeAngle(v[3])};
    if (!poses.empty() && p.utime <= poses.back().utime)
      return R::Failure(where + "timestamp " + tokens[0] + " is not after the previous line's");
    poses.push_back(p);
  }
  return poses;
}

Result<std::vector<geometry::StampedPose>> LoadTrajectory(const std::string& path) {
  using R = Result<std::vector<geometry::StampedPose>>;
  std::ifstream in(path);
  if (!in) return R::Failure(path + ": cannot open trajectory file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto poses = ParseTrajectory(buffer.str(), path);
  if (poses && poses->empty()) return R::Failure(path + ": no poses in the trajectory file");
  return poses;
}

Status SaveTrajectory(const std::string& path, const std::vector<geometry::StampedPose>& poses,
                      const std::string& comment) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::Failure(path + ": cannot write trajectory");
  std::fprintf(f, "# timestamp_s x_m y_m theta_rad  (%s)\n", comment.c_str());
  for (const auto& p : poses) std::fprintf(f, "%.6f %.5f %.5f %.6f\n", p.utime * 1e-6, p.pose.x, p.pose.y, p.pose.theta);
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) return Status::Failure(path + ": write failed");
  return OkStatus();
}

}  // namespace sonarfleet::io

#include "core/io/carmen_log.h"

#include <zlib.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/common/split.h"

namespace sonarfleet::io {
namespace {

using geometry::Pose2;

constexpr double kResetTolerance = 1e-4;  // m and rad: a reset repeats the laser pose

bool ParseDouble(const std::string& s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(*out);
}

bool ParseInt(const std::string& s, int* out) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || v < 0 || v > 100000) return false;
  *out = static_cast<int>(v);
  return true;
}

bool SamePose(const Pose2& a, const Pose2& b) {
  return std::abs(a.x - b.x) < kResetTolerance && std::abs(a.y - b.y) < kResetTolerance &&
         std::abs(geometry::NormalizeAngle(a.theta - b.theta)) < kResetTolerance;
}

// Reads tokens[first .. first+count) as doubles; false names nothing (caller does).
bool ParseDoubles(const std::vector<std::string>& tokens, size_t first, size_t count, double* out) {
  if (tokens.size() < first + count) return false;
  for (size_t i = 0; i < count; ++i) {
    if (!ParseDouble(tokens[first + i], &out[i])) return false;
  }
  return true;
}

// Ranges: finite and non-negative; anything else is kept as "no reading" (0).
bool ParseRanges(const std::vector<std::string>& tokens, size_t first, int n, std::vector<float>* out) {
  if (tokens.size() < first + n) return false;
  out->resize(n);
  for (int i = 0; i < n; ++i) {
    double r = 0.0;
    if (!ParseDouble(tokens[first + i], &r)) return false;
    (*out)[i] = r >= 0.0 ? static_cast<float>(r) : 0.0f;
  }
  return true;
}

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  std::string Line(const std::string& what) const {
    return source_ + ":" + std::to_string(line_) + ": " + what;
  }

  // Returns an empty string or the error.
  std::string Feed(const std::string& raw_line) {
    ++line_;
    std::vector<std::string> tokens = SplitWhitespace(raw_line);
    if (tokens.empty()) return "";
    const std::string& kind = tokens[0];
    if (kind == "FLASER") return Flaser(tokens);
    if (kind == "ROBOTLASER1") return RobotLaser(tokens);
    if (kind == "ODOM") return Odom(tokens);
    ++log_.lines_skipped;
    return "";
  }

  CarmenLog Finish() { return std::move(log_); }

 private:
  std::string Flaser(const std::vector<std::string>& t) {
    int n = 0;
    if (t.size() < 2 || !ParseInt(t[1], &n)) return Line("FLASER: bad beam count");
    CarmenScan scan;
    if (!ParseRanges(t, 2, n, &scan.ranges_m)) return Line("FLASER: expected " + std::to_string(n) + " ranges");
    double v[7];
    if (!ParseDoubles(t, 2 + n, 7, v)) return Line("FLASER: expected x y theta odom_x odom_y odom_theta timestamp");
    FlaserBeamGeometry(n, &scan.angle_min_rad, &scan.angle_increment_rad);
    scan.logged_pose = Pose2(v[0], v[1], v[2]);
    scan.timestamp_s = v[6];
    AddScan(std::move(scan), Pose2(v[3], v[4], v[5]));
    return "";
  }

  std::string RobotLaser(const std::vector<std::string>& t) {
    double head[6];  // type start fov resolution max_range accuracy
    if (!ParseDoubles(t, 1, 6, head)) return Line("ROBOTLASER1: bad header");
    int n = 0;
    if (t.size() < 9 || !ParseInt(t[8], &n)) return Line("ROBOTLASER1: bad beam count");
    CarmenScan scan;
    if (!ParseRanges(t, 9, n, &scan.ranges_m)) return Line("ROBOTLASER1: expected " + std::to_string(n) + " ranges");
    int m = 0;
    const size_t rem_at = 9 + n;
    if (t.size() <= rem_at || !ParseInt(t[rem_at], &m)) return Line("ROBOTLASER1: bad remission count");
    double v[12];  // laser pose, robot pose, tv rv forward side turn_axis, timestamp
    if (!ParseDoubles(t, rem_at + 1 + m, 12, v)) return Line("ROBOTLASER1: expected poses and timestamp");
    scan.angle_min_rad = head[1];
    scan.angle_increment_rad = head[3];
    scan.max_range_m = head[4];
    const Pose2 robot(v[3], v[4], v[5]);
    scan.laser_offset = Between(robot, Pose2(v[0], v[1], v[2]));
    scan.logged_pose = robot;
    scan.timestamp_s = v[11];
    AddScan(std::move(scan), robot);
    return "";
  }

  std::string Odom(const std::vector<std::string>& t) {
    double v[7];
    if (!ParseDoubles(t, 1, 7, v)) return Line("ODOM: expected x y theta tv rv accel timestamp");
    const Pose2 raw(v[0], v[1], v[2]);
    const bool after_laser = last_was_laser_;
    last_was_laser_ = false;
    if (after_laser && SamePose(raw, log_.scans.back().logged_pose)) {
      // A reset: keep the continuous frame continuous across it.
      if (have_raw_) anchor_ = anchor_ * last_raw_ * raw.Inverse();
      else anchor_ = Pose2();
      last_raw_ = raw;
      have_raw_ = true;
      ++log_.resets_removed;
      return "";
    }
    last_raw_ = raw;
    have_raw_ = true;
    log_.odometry.push_back({v[6], anchor_ * raw, v[3], v[4]});
    return "";
  }

  void AddScan(CarmenScan scan, const Pose2& line_odometry) {
    scan.odometry = have_raw_ ? anchor_ * last_raw_ : line_odometry;
    scan.odometry_before = log_.odometry.size();
    log_.scans.push_back(std::move(scan));
    last_was_laser_ = true;
  }

  std::string source_;
  int line_ = 0;
  CarmenLog log_;
  Pose2 anchor_;       // continuous frame = anchor_ * raw ODOM pose
  Pose2 last_raw_;
  bool have_raw_ = false;
  bool last_was_laser_ = false;
};

}  // namespace

void FlaserBeamGeometry(int num_beams, double* angle_min_rad, double* angle_increment_rad) {
  *angle_min_rad = -M_PI / 2.0;
  if (num_beams <= 1) {
    *angle_increment_rad = 0.0;
    return;
  }
  *angle_increment_rad = (num_beams % 2 == 1) ? M_PI / (num_beams - 1) : M_PI / num_beams;
}

Result<CarmenLog> ParseCarmenLogText(const std::string& text, const std::string& source) {
  Parser parser(source);
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (std::string e = parser.Feed(line); !e.empty()) return Result<CarmenLog>::Failure(e);
  }
  return parser.Finish();
}

Result<CarmenLog> LoadCarmenLog(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");  // also reads uncompressed files
  if (f == nullptr) return Result<CarmenLog>::Failure(path + ": cannot open");
  std::string text;
  char buffer[1 << 16];
  int n = 0;
  while ((n = gzread(f, buffer, sizeof(buffer))) > 0) text.append(buffer, n);
  int err = 0;
  const char* msg = gzerror(f, &err);
  const bool failed = n < 0 || (err != Z_OK && err != Z_STREAM_END);
  const std::string reason = failed && msg ? msg : "";
  gzclose(f);
  if (failed) return Result<CarmenLog>::Failure(path + ": read error (" + reason + ")");
  return ParseCarmenLogText(text, path);
}

}  // namespace sonarfleet::io

// localize-real [--data DIR] [--logs intel,aces,freiburg-079,csail,freiburg-101] [--starts N]
//               [--run-m M] [--model NAME] [--seed S] [--out-dir DIR] [--map navigation|sonar|laser]
//               (scripts/eval localize-real)
//               [--motion-noise F] [--likelihood-exponent E] [--max-particles N] [--max-injection F]
//               (filter experiments; the defaults are the agent's)
// Issue 4 item 7: sonar MCL on REAL data. For each corrected CARMEN log of DIR:
//  1. carmen2lcm --virtual-sonar MODEL (default config/robots/pioneer-front.yaml, 8 sonars
//     over the front half so the 180-deg laser covers them): LASER_, SONAR_, ODOM_ (the real
//     raw odometry, resets removed) and GROUND_TRUTH_r0 (the log's corrected poses);
//  2. the map with known poses (the corrected ones), as `calibration-rig map --out` makes
//     it for the fleet: the navigation map (laser walls and free space, sonar-only
//     obstacles; mapping::MapDriveForNavigation). --map sonar: the sonar map alone
//     (calibration-rig map --sonar-out, one pass); --map laser: the laser map alone. How the
//     readings fit the map at the corrected poses (agents::FitAtPoses) is reported as fit_*;
//  3. fleet-agent --replay's localization from a uniform prior, started at N evenly spaced
//     offsets into the log (each start a run of M m, default 100), scored against the
//     corrected poses; the same starts once more from the reference pose (0.1 m / 3 deg:
//     tracking_* keys), which tells the filter's tracking apart from its global search.
// Converged: localized and within 0.3 m / 10 deg of the reference for 5 updates in a row,
// within 15 m of travel (the simulation floor's rule); RMSE over the run's updates after
// convergence (rmse_localized_m: those the agent said localized); false localized:
// localized while more than 1 m off, over all its updates.
// Each run's estimates go to OUT/<log>-start<K>-<global|tracking>.txt (fleet-agent
// --replay's format), each map to OUT/<log>-<map>-map.yaml.
// The corrected poses are a SLAM result, not ground truth (a few cm). Prints a table to
// stderr and ONE JSON object keyed by log name on the last stdout line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "agents/node/reference_fit.h"
#include "agents/node/replay.h"
#include "calibration-rig/node/calibrate_command.h"
#include "calibration-rig/node/carmen_import.h"
#include "calibration-rig/node/rig_model.h"
#include "core/common/flags.h"
#include "core/common/split.h"
#include "core/io/map_io.h"
#include "core/localization/sonar_range_table.h"
#include "core/mapping/drive_navigation_map.h"
#include "core/mapping/sonar_mapper.h"
#include "core/mapping/trajectory.h"

using namespace sonarfleet;

namespace {

constexpr double kConvergedXyM = 0.3, kConvergedThetaRad = 10.0 * M_PI / 180.0, kFalseXyM = 1.0;
constexpr double kConvergeWithinM = 15.0;
constexpr int kConfirmUpdates = 5;

struct RunScore {
  bool converged = false;
  double travel_to_converge_m = -1.0;
  double sum_sq_xy = 0.0, sum_sq_th = 0.0;
  int n_err = 0, updates = 0, false_localized = 0;
  double sum_sq_xy_localized = 0.0;  // the same, over the updates the agent said localized
  int n_localized = 0;
};

// One run's updates against the reference trajectory.
RunScore Score(const std::vector<agents::ReplayUpdate>& updates, const mapping::Trajectory& reference,
               double run_m) {
  RunScore s;
  int streak = 0;
  double travel = 0.0, candidate = 0.0;
  std::optional<geometry::Pose2> last;
  for (const auto& u : updates) {
    const auto truth = reference.At(u.utime);
    if (!truth) continue;
    if (last) travel += (truth->translation() - last->translation()).norm();
    last = truth;
    if (travel > run_m) break;
    ++s.updates;
    const double err_xy = (u.pose.translation() - truth->translation()).norm();
    const double err_th = std::abs(geometry::NormalizeAngle(u.pose.theta - truth->theta));
    if (u.localized && err_xy > kFalseXyM) ++s.false_localized;
    if (!s.converged) {
      if (u.localized && err_xy <= kConvergedXyM && err_th <= kConvergedThetaRad) {
        if (streak++ == 0) candidate = travel;
        if (streak >= kConfirmUpdates && candidate <= kConvergeWithinM) {
          s.converged = true;
          s.travel_to_converge_m = candidate;
        }
      } else {
        streak = 0;
      }
    } else {
      s.sum_sq_xy += err_xy * err_xy;
      s.sum_sq_th += err_th * err_th;
      ++s.n_err;
      if (u.localized) s.sum_sq_xy_localized += err_xy * err_xy, ++s.n_localized;
    }
  }
  return s;
}

// Runs of one log and one mode (global or tracking) together.
struct Tally {
  std::vector<double> travel;
  int runs = 0, converged = 0, updates = 0, false_localized = 0, n_err = 0, n_localized = 0;
  double sum_sq_xy = 0.0, sum_sq_th = 0.0, sum_sq_xy_localized = 0.0;
  void Add(const RunScore& s) {
    ++runs;
    converged += s.converged;
    if (s.converged) travel.push_back(s.travel_to_converge_m);
    updates += s.updates, false_localized += s.false_localized;
    sum_sq_xy += s.sum_sq_xy, sum_sq_th += s.sum_sq_th, n_err += s.n_err;
    sum_sq_xy_localized += s.sum_sq_xy_localized, n_localized += s.n_localized;
  }
  double ConvergedRate() const { return runs ? double(converged) / runs : 0.0; }
  double RmseM() const { return n_err ? std::sqrt(sum_sq_xy / n_err) : NAN; }
  double RmseLocalizedM() const { return n_localized ? std::sqrt(sum_sq_xy_localized / n_localized) : NAN; }
  double RmseDeg() const { return n_err ? std::sqrt(sum_sq_th / n_err) * 180.0 / M_PI : NAN; }
  double FalseRate() const { return updates ? double(false_localized) / updates : 0.0; }
};

// JSON number, null when not finite (nothing converged).
std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags(argc, argv, {"help"});
  if (flags.Bool("help")) {
    std::printf("usage: localize-real [--data DIR] [--logs a,b] [--starts N] [--run-m M] [--model NAME] [--seed S]\n"
                "                     [--out-dir DIR] [--map navigation|sonar|laser]\n");
    return 0;
  }
  const std::string data = flags.String("data", "../shared/data/carmen-corrected");
  const auto logs = Split(flags.String("logs", "intel,aces,freiburg-079,csail,freiburg-101"));
  const int starts = static_cast<int>(flags.Int("starts", 5));
  const std::string model_name = flags.String("model", "pioneer-front");
  const uint64_t seed = static_cast<uint64_t>(flags.Int("seed", 1));
  const double run_m = flags.Double("run-m", 100.0);
  localization::SonarLocalizerOptions lo;
  auto& mcl = lo.mcl;
  const double motion_noise = flags.Double("motion-noise", 1.0);  // scales the odometry noise model
  mcl.alpha_rot_from_rot *= motion_noise, mcl.alpha_rot_from_trans *= motion_noise;
  mcl.alpha_trans_from_trans *= motion_noise, mcl.alpha_trans_from_rot *= motion_noise;
  mcl.likelihood_exponent = flags.Double("likelihood-exponent", mcl.likelihood_exponent);
  mcl.max_particles = static_cast<int>(flags.Int("max-particles", mcl.max_particles));
  mcl.max_injection_fraction = flags.Double("max-injection", mcl.max_injection_fraction);
  const std::string out_dir = flags.String("out-dir", "localize-real");
  const std::string map_kind = flags.String("map", "navigation");
  std::string errors = flags.Errors();
  if (errors.empty() && map_kind != "navigation" && map_kind != "sonar" && map_kind != "laser")
    errors = "--map must be navigation, sonar or laser, not '" + map_kind + "'";
  if (errors.empty() && !(starts >= 1 && starts <= 100)) errors = "--starts must be 1..100";
  if (errors.empty() && !(run_m >= 20.0)) errors = "--run-m must be at least 20 m";
  if (!errors.empty()) {
    std::fprintf(stderr, "localize-real: %s\n", errors.c_str());
    return 2;
  }
  auto model = rig::LoadRigModel(model_name);
  if (!model) {
    std::fprintf(stderr, "localize-real: %s\n", model.error().c_str());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  std::string json = "{";
  for (const std::string& name : logs) {
    const std::string in = data + "/" + name + "-corrected.log.gz", lcm_log = out_dir + "/" + name + ".lcmlog";
    rig::CarmenImportOptions io;
    io.virtual_sonar = *model;
    io.kinematics = model->kinematics;
    auto imported = rig::ImportCarmenFile(in, io, lcm_log);
    if (!imported) {
      std::fprintf(stderr, "localize-real: %s\n", imported.error().c_str());
      return 1;
    }
    auto recorded = rig::ReadCalibrationLog(lcm_log, io.robot_id);
    if (!recorded) {
      std::fprintf(stderr, "localize-real: %s\n", recorded.error().c_str());
      return 1;
    }
    std::vector<geometry::StampedPose> poses;
    for (const auto& g : recorded->ground_truth)
      if (poses.empty() || g.utime > poses.back().utime) poses.push_back({g.utime, g.pose});
    // The corrected poses are one per scan, seconds apart: no gaps within the log.
    mapping::TrajectoryOptions to;
    to.max_gap_s = 120.0;
    const mapping::Trajectory reference(std::move(poses), to);
    if (reference.size() < 2) {
      std::fprintf(stderr, "localize-real: %s: no reference poses\n", in.c_str());
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto geometry = mapping::CoveringGeometry(reference, model->sonar.model.max_range_m + 0.5, 0.05);
    grid::OccupancyGrid map;
    if (map_kind == "sonar") {
      map = mapping::BuildSonarMap(geometry, *model, {}, recorded->input.sonar, reference)->map();
    } else {
      auto drive = mapping::MapDriveForNavigation(geometry, *model, recorded->input.sonar, recorded->input.scans,
                                                  reference, 3);
      if (!drive) {
        std::fprintf(stderr, "localize-real: %s: %s\n", in.c_str(), drive.error().c_str());
        return 1;
      }
      map = map_kind == "laser" ? std::move(drive->laser) : std::move(drive->navigation.map);
    }
    auto table = std::make_shared<const localization::SonarRangeTable>(map, model->sonar.model);
    if (auto saved = io::SaveRosMap(map, out_dir + "/" + name + "-" + map_kind + "-map.yaml"); !saved)
      std::fprintf(stderr, "localize-real: %s\n", saved.error().c_str());
    const agents::ReferenceFit fit = agents::FitAtPoses(*table, *model, mcl, recorded->input.sonar, reference);
    std::fprintf(stderr,
                 "%-13s %s map: at the corrected poses %.1f %% of %lld readings agree, %.1f %% longer than the map "
                 "says, %.1f %% shorter, %.1f %% silent\n",
                 name.c_str(), map_kind.c_str(), 100 * fit.Share(fit.agree), static_cast<long long>(fit.readings),
                 100 * fit.Share(fit.longer), 100 * fit.Share(fit.shorter), 100 * fit.Share(fit.silent));
    const double prep_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // Starts evenly spaced over the log, the last one 2/3 in (leaving travel to converge);
    // each from the uniform prior (global) and, as a diagnosis, from the reference pose.
    const int64_t first = reference.poses().front().utime, last = reference.poses().back().utime;
    Tally global, tracking;
    for (int k = 0; k < starts; ++k) {
      const int64_t start = first + static_cast<int64_t>((last - first) * (2.0 / 3.0) * k / std::max(1, starts - 1));
      for (const bool track : {false, true}) {
        const std::string trace =
            out_dir + "/" + name + "-start" + std::to_string(k) + (track ? "-tracking" : "-global") + ".txt";
        auto replay = agents::ReplayLocalization(lcm_log, io.robot_id, table, *model, lo, seed + k, trace, start,
                                                 track ? reference.At(start) : std::nullopt);
        if (!replay) {
          std::fprintf(stderr, "localize-real: %s\n", replay.error().c_str());
          return 1;
        }
        const RunScore s = Score(replay->trajectory, reference, run_m);
        (track ? tracking : global).Add(s);
        std::fprintf(stderr, "%-13s start %d (%4.0f s in) %-8s: %s, rmse %.3f m %.2f deg, false %d/%d\n", name.c_str(),
                     k, (start - first) * 1e-6, track ? "tracking" : "global",
                     s.converged ? ("converged after " + Fixed(s.travel_to_converge_m, 1) + " m").c_str()
                                 : "NOT converged within 15 m",
                     s.n_err ? std::sqrt(s.sum_sq_xy / s.n_err) : 0.0,
                     s.n_err ? std::sqrt(s.sum_sq_th / s.n_err) * 180 / M_PI : 0.0, s.false_localized, s.updates);
      }
    }
    json += std::string(json.size() > 1 ? ", " : "") + "\"" + name + "\": {\"runs\": " + std::to_string(starts) +
            ", \"converged_rate\": " + Fixed(global.ConvergedRate(), 3) +
            ", \"travel_to_converge_m_median\": " + Fixed(Median(global.travel), 2) +
            ", \"rmse_m\": " + Fixed(global.RmseM(), 4) + ", \"rmse_deg\": " + Fixed(global.RmseDeg(), 3) +
            ", \"rmse_localized_m\": " + Fixed(global.RmseLocalizedM(), 4) +
            ", \"false_localized_rate\": " + Fixed(global.FalseRate(), 4) +
            ", \"tracking_converged_rate\": " + Fixed(tracking.ConvergedRate(), 3) +
            ", \"tracking_rmse_m\": " + Fixed(tracking.RmseM(), 4) +
            ", \"tracking_rmse_deg\": " + Fixed(tracking.RmseDeg(), 3) +
            ", \"tracking_rmse_localized_m\": " + Fixed(tracking.RmseLocalizedM(), 4) +
            ", \"tracking_false_localized_rate\": " + Fixed(tracking.FalseRate(), 4) +
            ", \"map\": \"" + map_kind + "\", \"fit_agree\": " + Fixed(fit.Share(fit.agree), 3) +
            ", \"fit_longer\": " + Fixed(fit.Share(fit.longer), 3) + ", \"fit_shorter\": " + Fixed(fit.Share(fit.shorter), 3) +
            ", \"fit_silent\": " + Fixed(fit.Share(fit.silent), 3) +
            ", \"fit_log_likelihood\": " + Fixed(fit.mean_log_likelihood, 3) +
            ", \"scans\": " + std::to_string(imported->scans) +
            ", \"sonar_readings_valid\": " + std::to_string(imported->sonar_readings.Get("valid")) +
            ", \"map_and_table_s\": " + Fixed(prep_s, 2) + ", \"table_mb\": " + Fixed(table->memory_bytes() / 1e6, 2) +
            "}";
  }
  std::printf("%s}\n", json.c_str());
  return 0;
}

#include "sim/engine/sonar_agreement.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/grid/small_obstacles.h"
#include "core/sensors/sonar_model.h"

namespace sonarfleet::sim {

namespace {

// Tells what a sonar ray hit by casting it again in scenes with less in them.
class TargetFinder {
 public:
  TargetFinder(const World& world, double post_max_size_m)
      : full_(WorldScene(world)),
        walls_(full_.walls(), {}),
        walls_glass_(full_.walls(), world.glass),
        map_(world.map),
        posts_(grid::SmallObstacleMask(world.map, post_max_size_m)) {}

  const sensors::RangeScene& scene() const { return full_; }
  const std::vector<uint8_t>& posts() const { return posts_; }

  // The simulator's cone (sensors::SimulateSonarEcho's rays): what its direct echo comes
  // from, and whether any ray hit a post.
  ConeTarget Look(const geometry::Pose2& sensor, const sensors::SonarModelOptions& o, bool* holds_post) const {
    const int n = std::max(1, o.rays_per_cone);
    const double cos_critical = std::cos(o.critical_angle_rad);
    double nearest = std::numeric_limits<double>::infinity();
    ConeTarget target = ConeTarget::kNothing;
    bool grazing = false;
    *holds_post = false;
    for (int i = 0; i < n; ++i) {
      const double angle = sensor.theta + (n == 1 ? 0.0 : -o.half_angle_rad + 2.0 * o.half_angle_rad * i / (n - 1));
      const sensors::RayHit h = full_.Cast(sensor.translation(), angle, o.max_range_m, sensors::SensorKind::kSonar);
      if (!h.hit) continue;
      const ConeTarget t = RayTarget(sensor.translation(), angle, h);
      *holds_post = *holds_post || t == ConeTarget::kPost;
      const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
      if (-h.normal.dot(d) < cos_critical) {
        grazing = true;
      } else if (h.range_m < nearest) {
        nearest = h.range_m;
        target = t;
      }
    }
    return std::isfinite(nearest) ? target : grazing ? ConeTarget::kGrazing : ConeTarget::kNothing;
  }

 private:
  ConeTarget RayTarget(const Eigen::Vector2d& o, double angle, const sensors::RayHit& h) const {
    constexpr double kEps = 1e-6;
    const double reach = h.range_m + 0.1;
    const sensors::RayHit g = walls_glass_.Cast(o, angle, reach, sensors::SensorKind::kSonar);
    if (!g.hit || h.range_m < g.range_m - kEps) return ConeTarget::kTableTop;
    const sensors::RayHit w = walls_.Cast(o, angle, reach, sensors::SensorKind::kSonar);
    if (!w.hit || g.range_m < w.range_m - kEps) return ConeTarget::kWall;  // glass is a wall to a sonar
    const bool post = grid::HitIsSmallObstacle(map_, posts_, o, Eigen::Vector2d(std::cos(angle), std::sin(angle)), h.range_m);
    return post ? ConeTarget::kPost : ConeTarget::kWall;
  }

  sensors::RangeScene full_, walls_, walls_glass_;
  const grid::OccupancyGrid& map_;
  std::vector<uint8_t> posts_;
};

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

const char* ConeTargetName(ConeTarget target) {
  switch (target) {
    case ConeTarget::kWall: return "wall";
    case ConeTarget::kTableTop: return "table_top";
    case ConeTarget::kPost: return "post";
    case ConeTarget::kGrazing: return "grazing_only";
    case ConeTarget::kNothing: return "nothing";
  }
  return "?";
}

void AgreementTally::Add(const AgreementTally& o) {
  readings += o.readings, agree += o.agree, silent += o.silent, longer += o.longer, neutral += o.neutral;
  evidence += o.evidence, longer_by_m += o.longer_by_m;
}

std::string AgreementTally::Json() const {
  const double n = std::max(1, readings);
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "{\"readings\": %d, \"agree\": %.4f, \"silent\": %.4f, \"longer\": %.4f, \"neutral\": %.4f, "
                "\"evidence_per_reading\": %.4f, \"longer_by_m_mean\": %.3f}",
                readings, agree / n, silent / n, longer / n, neutral / n, EvidencePerReading(),
                longer ? longer_by_m / longer : 0.0);
  return buf;
}

std::string SonarAgreementResult::Json() const {
  std::string s = "{\"poses\": " + std::to_string(poses) + ", \"poses_near_posts\": " + std::to_string(poses_near_posts) +
                  ", \"all\": " + all.Json() + ", \"near_posts\": " + near_posts.Json() +
                  ", \"away_from_posts\": " + away_from_posts.Json() + ", \"cone_holds_post\": " + cone_holds_post.Json() +
                  ", \"wrong_place\": " + wrong_place.Json() + ", \"fragile\": " + fragile.Json() +
                  ", \"wrong_place_fragile\": " + wrong_place_fragile.Json() + ", \"patches\": " + std::to_string(patches) +
                  ", \"patches_not_negative\": " + std::to_string(patches_not_negative) +
                  ", \"worst_patch\": {\"evidence_per_reading\": " + Fixed(worst_patch_evidence, 4) +
                  ", \"x\": " + Fixed(worst_patch_x, 2) + ", \"y\": " + Fixed(worst_patch_y, 2) + "}" +
                  ", \"by_target\": {";
  for (int t = 0; t < kNumConeTargets; ++t)
    s += std::string(t ? ", " : "") + "\"" + ConeTargetName(static_cast<ConeTarget>(t)) + "\": " + by_target[t].Json();
  return s + "}}";
}

SonarAgreementResult MeasureSonarAgreement(const World& world,
                                           std::shared_ptr<const localization::SonarRangeTable> table,
                                           const SonarAgreementOptions& options) {
  SonarAgreementResult result;
  const WorldRobot& robot = world.robots.at(options.robot);
  const robot::RobotModel& filter_model = options.filter_uses_truth ? robot.truth : robot.nominal;
  const localization::SonarMcl mcl(table, filter_model, options.mcl, options.seed);
  // Classes come from a filter that counts every reading (fragile ones too); the evidence from `mcl`.
  localization::MclOptions counting_options = options.mcl;
  counting_options.evidence_fragile_weight = 1.0;
  counting_options.evidence_fragile_silent = counting_options.evidence_fragile_longer = -1.0;
  const localization::SonarMcl counting(table, filter_model, counting_options, options.seed);
  auto classify = [&](const geometry::Pose2& at, const localization::SonarObservation& obs, AgreementTally* t) {
    const double c = counting.ConsistencyAt(at, {obs}).evidence;
    t->readings = 1;
    t->evidence = mcl.ConsistencyAt(at, {obs}).evidence;
    t->agree = std::abs(c - options.mcl.evidence_agree) < 1e-9;
    t->silent = std::abs(c - options.mcl.evidence_silent) < 1e-9;
    t->longer = std::abs(c - options.mcl.evidence_longer) < 1e-9;
    t->neutral = 1 - t->agree - t->silent - t->longer;
  };
  auto fragile_at = [&](const geometry::Pose2& at, int index) {
    for (const robot::SonarMount& fm : filter_model.sonar.mounts) {
      if (fm.index != index) continue;
      const geometry::Pose2 fs = at * fm.pose;
      const int bin = (table->HeadingBin(at.theta) + table->HeadingBin(fm.pose.theta)) % table->heading_bins();
      return table->Fragile(static_cast<float>(fs.x), static_cast<float>(fs.y), bin);
    }
    return false;
  };
  const TargetFinder finder(world, options.post_max_size_m);
  const grid::GridGeometry& mg = world.map.geometry();
  std::vector<Eigen::Vector2d> post_cells;
  for (int i = 0; i < mg.num_cells(); ++i)
    if (finder.posts()[i]) post_cells.push_back(mg.CellCenter(i % mg.width, i / mg.width));
  const std::vector<int32_t>& cells = table->robot_cells();
  if (cells.empty()) return result;
  const grid::GridGeometry& tg = table->geometry();
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double step = table->options().range_step_m;
  const sensors::SonarModelOptions& sonar = robot.truth.sonar.model;
  // Patches over the map: evidence sum and readings.
  const double patch = std::max(options.patch_m, mg.resolution_m);
  const int pw = static_cast<int>(std::ceil(mg.width_m() / patch)), ph = static_cast<int>(std::ceil(mg.height_m() / patch));
  std::vector<double> patch_sum(static_cast<size_t>(pw) * ph, 0.0);
  std::vector<int> patch_n(patch_sum.size(), 0);
  for (int k = 0; k < options.poses; ++k) {
    const int32_t cell = cells[rng() % cells.size()];
    const Eigen::Vector2d corner = tg.CellCenter(cell % tg.width, cell / tg.width) - 0.5 * tg.resolution_m * Eigen::Vector2d::Ones();
    const geometry::Pose2 pose(corner.x() + tg.resolution_m * u01(rng), corner.y() + tg.resolution_m * u01(rng),
                               2.0 * M_PI * u01(rng) - M_PI);
    double post_distance = std::numeric_limits<double>::infinity();
    for (const auto& c : post_cells) post_distance = std::min(post_distance, (c - pose.translation()).norm());
    const bool near = post_distance <= options.near_post_m;
    ++result.poses;
    result.poses_near_posts += near;
    const double a = 2.0 * M_PI * u01(rng);
    const geometry::Pose2 wrong =
        options.wrong_mirror_about
            ? geometry::Pose2(2.0 * options.wrong_mirror_about->x() - pose.x, 2.0 * options.wrong_mirror_about->y() - pose.y,
                              pose.theta + M_PI)
            : geometry::Pose2(pose.x + options.wrong_offset_m * std::cos(a), pose.y + options.wrong_offset_m * std::sin(a),
                              pose.theta);
    const Eigen::Vector2i wc = tg.WorldToCell(wrong.translation());
    // robot_cells() is in row order: where the robot fits.
    const bool wrong_fits = tg.Contains(wc) && std::binary_search(cells.begin(), cells.end(), tg.Index(wc.x(), wc.y()));
    const int px = std::clamp(static_cast<int>((pose.x - mg.origin.x) / patch), 0, pw - 1);
    const int py = std::clamp(static_cast<int>((pose.y - mg.origin.y) / patch), 0, ph - 1);
    for (const robot::SonarMount& m : robot.truth.sonar.mounts) {
      const geometry::Pose2 sensor = pose * m.pose;
      const sensors::SonarEcho echo = sensors::SimulateSonarEcho(finder.scene(), sensor, sonar, rng);
      const localization::SonarObservation obs{m.index, echo.range_m, echo.status == sensors::SonarStatus::kValid};
      AgreementTally t;
      classify(pose, obs, &t);
      const double e = t.evidence;
      if (t.longer) {
        // The filter's expectation for this sonar (its mount may differ from the true one).
        for (const robot::SonarMount& fm : filter_model.sonar.mounts) {
          if (fm.index != m.index) continue;
          const geometry::Pose2 fs = pose * fm.pose;
          const uint8_t code = table->Lookup(static_cast<float>(fs.x), static_cast<float>(fs.y), table->HeadingBin(fs.theta));
          if (code <= localization::SonarRangeTable::kMaxRangeCode) t.longer_by_m = echo.range_m - code * step;
        }
      }
      if (fragile_at(pose, m.index)) result.fragile.Add(t);
      bool holds_post = false;
      const ConeTarget target = finder.Look(sensor, sonar, &holds_post);
      result.all.Add(t);
      patch_sum[py * pw + px] += e;
      ++patch_n[py * pw + px];
      if (wrong_fits) {
        AgreementTally w;
        classify(wrong, obs, &w);
        if (fragile_at(wrong, m.index)) result.wrong_place_fragile.Add(w);
        result.wrong_place.Add(w);
      }
      (near ? result.near_posts : result.away_from_posts).Add(t);
      result.by_target[static_cast<int>(target)].Add(t);
      if (holds_post) result.cone_holds_post.Add(t);
    }
  }
  result.worst_patch_evidence = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < pw * ph; ++i) {
    if (patch_n[i] < std::max(1, options.patch_min_readings)) continue;
    const double mean = patch_sum[i] / patch_n[i];
    ++result.patches;
    result.patches_not_negative += mean >= 0.0;
    if (mean > result.worst_patch_evidence) {
      result.worst_patch_evidence = mean;
      result.worst_patch_x = mg.origin.x + (i % pw + 0.5) * patch;
      result.worst_patch_y = mg.origin.y + (i / pw + 0.5) * patch;
    }
  }
  if (result.patches == 0) result.worst_patch_evidence = 0.0;
  return result;
}

}  // namespace sonarfleet::sim

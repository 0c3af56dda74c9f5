#include "core/slam/scan_matcher.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace sonarfleet::slam {
namespace {

using geometry::Pose2;

struct NormalEquations {
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double cost = 0;
  double value_sum = 0;
};

// Seed 001 eq. (4)-(5): residual r_i = 1 - M(S_i(xi)), Jacobian grad M * dS_i/dxi.
NormalEquations Linearize(const GridLevel& level, const std::vector<Eigen::Vector2d>& points, const Pose2& pose) {
  NormalEquations ne;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const Eigen::Vector2d t = pose.translation();
  Eigen::Vector2d grad;
  for (const auto& p : points) {
    const Eigen::Vector2d w(c * p.x() - s * p.y() + t.x(), s * p.x() + c * p.y() + t.y());
    const double m = level.Value(w, &grad);
    const double r = 1.0 - m;
    // dS/dtheta = (-s px - c py, c px - s py)
    const Eigen::Vector3d j(grad.x(), grad.y(), grad.x() * (-s * p.x() - c * p.y()) + grad.y() * (c * p.x() - s * p.y()));
    ne.h.noalias() += j * j.transpose();
    ne.b += j * r;
    ne.cost += r * r;
    ne.value_sum += m;
  }
  return ne;
}

double Cost(const GridLevel& level, const std::vector<Eigen::Vector2d>& points, const Pose2& pose) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  double cost = 0;
  for (const auto& p : points) {
    const Eigen::Vector2d w(c * p.x() - s * p.y() + pose.x, s * p.x() + c * p.y() + pose.y);
    const double r = 1.0 - level.Value(w);
    cost += r * r;
  }
  return cost;
}

Eigen::Vector3d PriorError(const Pose2& pose, const Pose2& prior) {
  return {pose.x - prior.x, pose.y - prior.y, geometry::NormalizeAngle(pose.theta - prior.theta)};
}

}  // namespace

double ScanMatcher::MeanOccupancy(const GridLevel& level, const std::vector<Eigen::Vector2d>& points,
                                  const Pose2& pose) {
  if (points.empty()) return 0;
  double sum = 0;
  for (const auto& p : points) sum += level.ProbabilityAt(pose * p);
  return sum / points.size();
}

Eigen::Matrix2d ScanMatcher::NormalInformation(const std::vector<Eigen::Vector2d>& points, double neighbour_max_m,
                                               int* num_normals) {
  Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
  int count = 0;
  const int n = static_cast<int>(points.size());
  for (int i = 2; i + 2 < n; ++i) {
    bool same_surface = true;
    for (int j = i - 2; j < i + 2 && same_surface; ++j)
      same_surface = (points[j + 1] - points[j]).norm() <= neighbour_max_m;
    if (!same_surface) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int j = i - 2; j <= i + 2; ++j) mean += points[j];
    mean /= 5.0;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int j = i - 2; j <= i + 2; ++j) cov += (points[j] - mean) * (points[j] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d normal = eig.eigenvectors().col(0);  // smallest spread: across the surface
    info += normal * normal.transpose();
    ++count;
  }
  if (num_normals != nullptr) *num_normals = count;
  return info;
}

double ScanMatcher::PriorPenalty(const Pose2& pose, const Pose2& prior) const {
  const Eigen::Vector3d e = PriorError(pose, prior);
  const double st = std::max(options_.prior_sigma_m, 1e-6), sr = std::max(options_.prior_sigma_rad, 1e-6);
  return options_.prior_score_weight * 0.5 * ((e.x() * e.x() + e.y() * e.y()) / (st * st) + e.z() * e.z() / (sr * sr));
}

std::vector<ScanMatcher::Candidate> ScanMatcher::Search(const GridLevel& level,
                                                        const std::vector<Eigen::Vector2d>& points,
                                                        const Pose2& prior) const {
  const double res = level.resolution_m();
  const int n_lin = static_cast<int>(std::ceil(options_.search_linear_window_m / res));
  const double step = std::max(options_.search_angular_step_rad, 1e-4);
  const int n_ang = static_cast<int>(std::ceil(options_.search_angular_window_rad / step));
  const int side = 2 * n_lin + 1;
  std::vector<float> scores(static_cast<size_t>(2 * n_ang + 1) * side * side, 0.f);
  std::vector<int> cx(points.size()), cy(points.size());
  const Eigen::Vector2d origin = level.origin_m();
  for (int a = -n_ang; a <= n_ang; ++a) {
    const double theta = prior.theta + a * step;
    const double c = std::cos(theta), s = std::sin(theta);
    for (size_t i = 0; i < points.size(); ++i) {
      const auto& p = points[i];
      cx[i] = static_cast<int>(std::floor((c * p.x() - s * p.y() + prior.x - origin.x()) / res));
      cy[i] = static_cast<int>(std::floor((s * p.x() + c * p.y() + prior.y - origin.y()) / res));
    }
    float* out = &scores[static_cast<size_t>(a + n_ang) * side * side];
    for (int oy = -n_lin; oy <= n_lin; ++oy)
      for (int ox = -n_lin; ox <= n_lin; ++ox) {
        float sum = 0;
        for (size_t i = 0; i < points.size(); ++i) sum += level.Probability(cx[i] + ox, cy[i] + oy);
        out[(oy + n_lin) * side + (ox + n_lin)] =
            sum / std::max<size_t>(1, points.size()) -
            static_cast<float>(PriorPenalty(Pose2(prior.x + ox * res, prior.y + oy * res, theta), prior));
      }
  }
  // Best distinct maxima: greedy in score order, at least 2 cells or 3 angle steps apart.
  std::vector<int> order(scores.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  const int keep = std::max(1, options_.num_candidates);
  std::partial_sort(order.begin(), order.begin() + std::min<size_t>(order.size(), 64), order.end(),
                    [&](int l, int r) { return scores[l] > scores[r]; });
  struct Cell {
    int a, x, y;
  };
  std::vector<Cell> chosen;
  std::vector<Candidate> out;
  for (size_t k = 0; k < std::min<size_t>(order.size(), 64) && static_cast<int>(out.size()) < keep; ++k) {
    const int idx = order[k];
    const Cell cell{idx / (side * side) - n_ang, idx % side - n_lin, (idx / side) % side - n_lin};
    bool distinct = true;
    for (const auto& o : chosen)
      if (std::abs(o.a - cell.a) <= 2 && std::abs(o.x - cell.x) <= 1 && std::abs(o.y - cell.y) <= 1) distinct = false;
    if (!distinct) continue;
    chosen.push_back(cell);
    // Cell offsets are whole cells from the prior, so the candidate keeps the prior's sub-cell phase.
    out.push_back({Pose2(prior.x + cell.x * res, prior.y + cell.y * res, prior.theta + cell.a * step),
                   scores[idx]});
  }
  return out;
}

int ScanMatcher::Refine(const GridLevel& level, const std::vector<Eigen::Vector2d>& points, const Pose2& prior,
                        Pose2* pose, bool* converged) const {
  const Eigen::Matrix3d w =
      Eigen::Vector3d(options_.prior_translation_weight, options_.prior_translation_weight,
                      options_.prior_rotation_weight)
          .asDiagonal();
  *converged = false;
  int it = 0;
  for (; it < options_.max_iterations_per_level; ++it) {
    const NormalEquations ne = Linearize(level, points, *pose);
    const Eigen::Vector3d e = PriorError(*pose, prior);
    const Eigen::Matrix3d h = ne.h + w;
    if (h.determinant() <= 1e-12) break;
    Eigen::Vector3d delta = h.ldlt().solve(ne.b - w * e);
    if (!delta.allFinite()) break;
    // Accept the step if the cost (map + prior) does not rise; else halve it.
    const double cost0 = ne.cost + e.dot(w * e);
    bool accepted = false;
    for (int halve = 0; halve < 4 && !accepted; ++halve, delta *= 0.5) {
      const Pose2 next(pose->x + delta.x(), pose->y + delta.y(), geometry::NormalizeAngle(pose->theta + delta.z()));
      const Eigen::Vector3d en = PriorError(next, prior);
      if (Cost(level, points, next) + en.dot(w * en) <= cost0) {
        *pose = next;
        accepted = true;
        if (std::hypot(delta.x(), delta.y()) < options_.convergence_translation_m &&
            std::abs(delta.z()) < options_.convergence_rotation_rad) {
          *converged = true;
          return it + 1;
        }
      }
    }
    if (!accepted) {  // no descent direction left: a minimum at this level's resolution
      *converged = true;
      return it + 1;
    }
  }
  return it;
}

ScanMatch ScanMatcher::Match(const MultiResolutionGrid& map, const std::vector<Eigen::Vector2d>& points,
                             const Pose2& prior) const {
  ScanMatch result;
  result.pose = prior;
  result.num_points = static_cast<int>(points.size());
  if (points.empty()) {
    result.degenerate = result.poor = true;
    return result;
  }
  // The endpoints matched on each level: those on observed map at the prior (see
  // observed_endpoints_only), the whole scan when too few are.
  std::vector<std::vector<Eigen::Vector2d>> matched(map.num_levels());
  for (int k = 0; k < map.num_levels(); ++k) {
    if (options_.observed_endpoints_only) {
      for (const auto& p : points)
        if (map.level(k).ObservedAt(prior * p)) matched[k].push_back(p);
    }
    if (static_cast<int>(matched[k].size()) < options_.min_points) matched[k] = points;
  }
  std::vector<Candidate> candidates;
  if (options_.search_linear_window_m > 0 || options_.search_angular_window_rad > 0) {
    const int level = std::clamp(options_.search_level, 0, map.num_levels() - 1);
    const std::vector<Eigen::Vector2d>& source = matched[level];
    std::vector<Eigen::Vector2d> sparse;
    const size_t keep = std::max(1, options_.max_search_points);
    const double stride = std::max(1.0, static_cast<double>(source.size()) / keep);
    for (double i = 0; i < source.size(); i += stride) sparse.push_back(source[static_cast<size_t>(i)]);
    candidates = Search(map.level(level), sparse, prior);
  }
  candidates.push_back({prior, 0.0});

  // Gauss-Newton on the coarsest level from every candidate; candidates that end at the
  // same pose (1 cm, 0.1 deg) are refined further only once.
  const int coarsest = map.num_levels() - 1;
  struct Refined {
    Pose2 pose;
    double search_score;
    int iterations;
    bool converged;
  };
  std::vector<Refined> refined;
  for (const auto& cand : candidates) {
    Refined r{cand.pose, cand.score, 0, false};
    r.iterations = Refine(map.level(coarsest), matched[coarsest], prior, &r.pose, &r.converged);
    bool duplicate = false;
    for (const auto& o : refined)
      duplicate = duplicate || (std::hypot(o.pose.x - r.pose.x, o.pose.y - r.pose.y) < 0.01 &&
                                std::abs(geometry::NormalizeAngle(o.pose.theta - r.pose.theta)) < 0.002);
    if (!duplicate) refined.push_back(r);
  }
  double best_score = -1e300;
  for (auto& r : refined) {
    for (int k = coarsest - 1; k >= 0; --k) {
      bool converged = false;
      r.iterations += Refine(map.level(k), matched[k], prior, &r.pose, &converged);
      r.converged = r.converged && converged;
    }
    double score = 0, ranked = 0;
    for (int k = 0; k < map.num_levels(); ++k) {
      double sum = 0;
      for (const auto& p : matched[k]) sum += map.level(k).Value(r.pose * p);
      const double mean = sum / static_cast<double>(matched[k].size());
      if (k == 0) score = mean;
      ranked += mean / map.num_levels();
    }
    ranked -= PriorPenalty(r.pose, prior);
    if (ranked > best_score) {
      best_score = ranked;
      result.pose = r.pose;
      result.score = score;
      result.search_score = r.search_score;
      result.iterations = r.iterations;
      result.converged = r.converged;
    }
  }

  const NormalEquations ne = Linearize(map.level(0), matched[0], result.pose);
  result.hessian = ne.h;
  const Eigen::Matrix3d w =
      Eigen::Vector3d(options_.prior_translation_weight, options_.prior_translation_weight,
                      options_.prior_rotation_weight)
          .asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(
      NormalInformation(points, options_.normal_neighbour_max_m));
  const double lmax = eig.eigenvalues()(1), lmin = eig.eigenvalues()(0);
  result.eigenvalue_ratio = lmax > 0 ? std::max(0.0, lmin) / lmax : 0.0;
  result.degenerate = result.num_points < options_.min_points ||
                      result.eigenvalue_ratio < options_.degenerate_eigenvalue_ratio;
  Eigen::Matrix3d info = ne.h;
  if (result.degenerate && lmax > 0) {
    // The scan's geometry does not constrain the direction v: whatever the map Hessian says
    // along it is grid texture, so only the prior informs it.
    Eigen::Matrix3d project = Eigen::Matrix3d::Identity();
    const Eigen::Vector2d v = eig.eigenvectors().col(0);
    project.topLeftCorner<2, 2>() -= v * v.transpose();
    info = project * info * project;
  }
  info += w;
  const double dof = std::max(1, static_cast<int>(matched[0].size()) - 3);
  if (info.determinant() > 1e-12) result.covariance = (ne.cost / dof) * info.inverse();
  else result.covariance = Eigen::Matrix3d::Identity() * 1e6;
  result.poor = result.score < options_.poor_match_score;
  return result;
}

}  // namespace sonarfleet::slam

#pragma once
// Loop closure for the laser SLAM front end (issue 3 item 5: the office map drifts). The
// front end's poses go in scan by scan; every keyframe (a pose after enough motion, with its
// scan's endpoints in the robot frame) is a node of an SE(2) pose graph, chained to the
// previous one by the front end's relative motion. Each new keyframe looks for older
// keyframes (not the last few, and only after some travel) within a radius that grows with
// the distance travelled since them; each candidate is verified by matching the scan, with a
// wide correlative search, against a local grid built from the candidate's neighbourhood of
// keyframes at their graph poses (ScanMatcher on a MultiResolutionGrid). A verified match is
// accepted when it agrees with the current graph or with another recent verified match (two
// keyframes implying the same correction); accepted closures are loop edges and the graph is
// optimised (PoseGraph: Cauchy kernel and a chi2 gate). Every scan's corrected pose is its
// keyframe's optimised pose composed with the front end's motion since that keyframe.
// Pure core: no clocks, no I/O.
#include <Eigen/Core>
#include <vector>

#include "core/geometry/pose2.h"
#include "core/slam/multires_grid.h"
#include "core/slam/pose_graph.h"
#include "core/slam/scan_matcher.h"

namespace sonarfleet::slam {

struct LoopCloserOptions {
  // Keyframes: a scan after this much motion since the last keyframe.
  double keyframe_distance_m = 0.4;
  double keyframe_angle_rad = 0.35;
  // Candidates.
  int exclude_recent_keyframes = 15;   // the last N keyframes are the front end's business
  double min_travel_m = 5.0;           // path length since the candidate
  double search_radius_m = 1.0;        // radius at min_travel_m ...
  double search_radius_per_m = 0.03;   // ... grown by this per metre travelled since the candidate
  double max_search_radius_m = 3.0;
  int max_candidates = 2;              // nearest first, at most one per neighbourhood
  int neighbourhood_keyframes = 5;     // the local map: keyframes c-N..c+N around candidate c
  // Endpoints farther than this from the robot stay out of keyframes (local maps and
  // matching): the CARMEN lasers reach 50-80 m and a local grid that large costs 10^7 cells
  // per candidate (Intel: 139 s in the back end with all of them).
  double max_keyframe_range_m = 20.0;
  // Verification: a correlative search as wide as the radius (capped), then Gauss-Newton.
  MultiResolutionGridOptions local_map;
  double max_search_window_m = 1.5;
  double search_angular_window_rad = 0.35;
  double min_score = 0.6;              // ScanMatch::score (mean map value at the endpoints)
  // Fraction of the scan's endpoints, at the matched pose, on cells the local map observed:
  // a scan from the far side of a wall or from a parallel corridor overlaps little.
  double min_overlap = 0.7;
  int min_points = 60;
  // Consistency: the correction a match implies (matched pose * graph pose^-1) must be within
  // this of the identity (agreeing with the graph) or of another verified match's correction
  // from the last consistency_keyframes keyframes.
  int consistency_keyframes = 4;
  double consistency_m = 0.15;
  double consistency_rad = 0.05;
  // Edge noise. Sequential edges: the front end's covariance of the later pose (capped) plus
  // a floor growing with the motion; loop edges: fixed.
  double odometry_sigma_m = 0.01;
  double odometry_sigma_per_m = 0.02;
  double odometry_sigma_rad = 0.002;
  double odometry_sigma_rad_per_rad = 0.02;
  double max_front_end_variance_m2 = 1.0;
  double loop_sigma_m = 0.05;
  double loop_sigma_rad = 0.01;
  // Closures that agree with the graph barely move it: the graph is optimised at once when
  // an added closure implies a correction above these, else after every N added closures.
  double optimise_correction_m = 0.05;
  double optimise_correction_rad = 0.01;
  int optimise_every_closures = 50;
  // While corrections keep coming, batch them: at least this many keyframes, and this
  // fraction of the graph, between optimisations (each costs about the graph's size, so
  // the total stays near linear in it: the office survey has 4000 keyframes).
  int min_keyframes_between_optimisations = 20;
  double min_graph_fraction_between_optimisations = 0.1;
  int optimise_max_iterations = 10;              // per optimisation while driving (Finish: the graph's)
  PoseGraphOptions graph;
};

struct LoopCloserStats {
  int keyframes = 0;
  int candidates_tested = 0;
  int matches_verified = 0;   // passed score / points / degeneracy
  int closures_added = 0;     // passed the consistency check: loop edges
  int closures_rejected = 0;  // switched off by the pose graph's gate
  int optimisations = 0;
  int graph_iterations = 0;
};

class LoopCloser {
 public:
  explicit LoopCloser(const LoopCloserOptions& options = {});

  // The front end's pose of the next scan (map frame) and its covariance; `points` are the
  // scan's endpoints in the robot frame and `ray_origin` the laser's position on the robot.
  // A degenerate scan (ScanMatch::degenerate) never becomes a loop closure.
  void AddScan(const geometry::Pose2& front_end_pose, const Eigen::Matrix3d& covariance,
               const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& ray_origin, bool degenerate);

  // The corrected pose of scan i (in the order added); of every scan.
  geometry::Pose2 Corrected(int scan) const;
  std::vector<geometry::Pose2> CorrectedPoses() const;

  // Optimises once more with every edge (AddScan already does after each closure).
  void Finish();

  const LoopCloserStats& stats() const { return stats_; }
  const PoseGraph& graph() const { return graph_; }

 private:
  struct Keyframe {
    int scan = 0;
    geometry::Pose2 front_end_pose;
    std::vector<Eigen::Vector2d> points;
    Eigen::Vector2d ray_origin = Eigen::Vector2d::Zero();
    double travelled_m = 0;
  };
  struct Verified {
    int keyframe = 0;
    PoseGraphEdge edge;
    geometry::Pose2 correction;  // matched pose * graph pose^-1, at verification (map frame)
    geometry::Pose2 local;       // graph pose^-1 * matched pose (the keyframe's frame)
  };
  void AddKeyframe(int scan, const geometry::Pose2& pose, const Eigen::Matrix3d& covariance,
                   const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& ray_origin);
  // Tests candidates for keyframe k; returns true when the graph should be optimised.
  bool SearchClosures(int k);
  bool Agrees(const geometry::Pose2& a, const geometry::Pose2& b) const;
  void OptimiseGraph(int max_iterations);

  LoopCloserOptions options_;
  PoseGraph graph_;
  std::vector<Keyframe> keyframes_;
  std::vector<int> scan_keyframe_;                 // per scan: its keyframe (at or before it)
  std::vector<geometry::Pose2> scan_front_end_;    // per scan: the front end's pose
  std::vector<Verified> recent_;                   // verified, not yet added
  bool large_correction_ = false;                  // an added closure moves the graph
  int closures_since_optimisation_ = 0;
  int last_optimised_keyframe_ = -1000000;
  double travelled_m_ = 0;
  LoopCloserStats stats_;
};

}  // namespace sonarfleet::slam

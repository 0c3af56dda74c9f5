// Checks the worlds of maps/: every robot must start in free space with at least
// kMinClearanceM to any occupied or unknown map cell, table top and glass pane, at least
// kMinSpacingM from every other robot, and in a drivable region (where its footprint
// fits) that does not reach the image border. The free region it starts in is reported
// too: one reaching the border (rays can leave the map) is a note, not a failure, since
// real SLAM maps have such laser streaks. Also checks the world file's keys strictly,
// like the simulator's loader (sim/engine/world.cc), and that robot models and the sonar
// indices of `true:` offsets exist.
//
// Build and run from the repository root:
//   g++ -std=c++17 -O2 maps/tools/check_worlds.cc -o /tmp/check_worlds $(pkg-config --cflags --libs opencv4 yaml-cpp)
//   /tmp/check_worlds maps/*.world.yaml
// Options: --robots-dir DIR (default: config/robots next to the world's maps/ folder),
//          --preview-dir DIR (writes DIR/NAME.png: map, tables, glass and robots).
// Prints one line per robot; exits 1 if any check fails, 2 on bad usage.
#include <yaml-cpp/yaml.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr double kMinClearanceM = 0.35;  // 0.17 m footprint radius + margin
constexpr double kMinSpacingM = 0.5;     // centre to centre
constexpr uint8_t kBlocked = 0, kOpen = 255;

struct Segment {
  cv::Point2d a, b;
};

struct Rect {
  cv::Point2d min, max;
};

struct Robot {
  std::string id, model;
  double x = 0, y = 0, theta_deg = 0;
  std::vector<int> offset_sonars;  // sonar indices named in `true:`
};

struct Map {
  std::string image_path;
  double resolution = 0;
  double origin_x = 0, origin_y = 0;
  cv::Mat free;  // CV_8U, row 0 = top (max y): kOpen where free, kBlocked where occupied or unknown
  cv::Mat occupied;  // CV_8U, kOpen where occupied (for previews)
  cv::Mat gray;      // the image as read
  int width() const { return free.cols; }
  int height() const { return free.rows; }
};

struct World {
  std::string path, name, map_yaml;
  std::vector<Segment> glass;
  std::vector<Rect> tables;
  std::vector<Robot> robots;
};

class Errors {
 public:
  explicit Errors(std::string file) : file_(std::move(file)) {}
  void Add(const std::string& where, const std::string& what) {
    std::cout << "ERROR " << file_ << ": " << (where.empty() ? "" : where + ": ") << what << "\n";
    ++count_;
  }
  int count() const { return count_; }

 private:
  std::string file_;
  int count_ = 0;
};

void CheckKeys(const YAML::Node& node, const std::string& where, const std::set<std::string>& allowed,
               Errors* errors) {
  if (!node.IsMap()) {
    errors->Add(where, "expected a mapping");
    return;
  }
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!allowed.count(key)) errors->Add(where, "unknown key '" + key + "'");
  }
}

std::vector<double> Numbers(const YAML::Node& node, size_t n, const std::string& where, Errors* errors) {
  if (!node.IsSequence() || node.size() != n) {
    errors->Add(where, "expected a list of " + std::to_string(n) + " numbers");
    return {};
  }
  std::vector<double> v;
  for (const auto& e : node) v.push_back(e.as<double>());
  return v;
}

// Parses a world file; returns false (after printing why) when it cannot be checked.
bool ReadWorld(const std::string& path, World* w, Errors* errors) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    errors->Add("", std::string("cannot parse: ") + e.what());
    return false;
  }
  try {
    CheckKeys(root, "", {"format_version", "name", "description", "map", "glass", "tables", "robots"}, errors);
    if (!root["format_version"] || root["format_version"].as<int>() != 1) errors->Add("format_version", "must be 1");
    if (!root["name"]) errors->Add("name", "missing");
    if (!root["map"]) {
      errors->Add("map", "missing");
      return false;
    }
    w->path = path;
    w->name = root["name"] ? root["name"].as<std::string>() : fs::path(path).stem().string();
    w->map_yaml = (fs::path(path).parent_path() / root["map"].as<std::string>()).string();
    if (root["glass"]) {
      for (size_t i = 0; i < root["glass"].size(); ++i) {
        const YAML::Node g = root["glass"][i];
        const std::string where = "glass[" + std::to_string(i) + "]";
        CheckKeys(g, where, {"from", "to"}, errors);
        auto a = Numbers(g["from"], 2, where + ".from", errors), b = Numbers(g["to"], 2, where + ".to", errors);
        if (a.size() == 2 && b.size() == 2) w->glass.push_back({{a[0], a[1]}, {b[0], b[1]}});
      }
    }
    if (root["tables"]) {
      for (size_t i = 0; i < root["tables"].size(); ++i) {
        const YAML::Node t = root["tables"][i];
        const std::string where = "tables[" + std::to_string(i) + "]";
        CheckKeys(t, where, {"min", "max"}, errors);
        auto a = Numbers(t["min"], 2, where + ".min", errors), b = Numbers(t["max"], 2, where + ".max", errors);
        if (a.size() == 2 && b.size() == 2) {
          if (a[0] >= b[0] || a[1] >= b[1]) errors->Add(where, "min must be below max on both axes");
          w->tables.push_back({{a[0], a[1]}, {b[0], b[1]}});
        }
      }
    }
    const YAML::Node robots = root["robots"];
    if (!robots || !robots.IsSequence() || robots.size() == 0) {
      errors->Add("robots", "expected a non-empty list");
      return false;
    }
    const std::regex id_re("[A-Za-z0-9-]{1,32}");
    std::set<std::string> ids;
    for (size_t i = 0; i < robots.size(); ++i) {
      const YAML::Node r = robots[i];
      const std::string where = "robots[" + std::to_string(i) + "]";
      CheckKeys(r, where, {"id", "model", "start", "true"}, errors);
      Robot robot;
      robot.id = r["id"] ? r["id"].as<std::string>() : "";
      robot.model = r["model"] ? r["model"].as<std::string>() : "";
      if (!std::regex_match(robot.id, id_re)) errors->Add(where + ".id", "'" + robot.id + "' is not [A-Za-z0-9-]{1,32}");
      if (!ids.insert(robot.id).second) errors->Add(where + ".id", "duplicate id '" + robot.id + "'");
      if (robot.model.empty()) errors->Add(where + ".model", "missing");
      auto s = Numbers(r["start"], 3, where + ".start", errors);
      if (s.size() == 3) robot.x = s[0], robot.y = s[1], robot.theta_deg = s[2];
      if (r["true"]) {
        const YAML::Node t = r["true"];
        CheckKeys(t, where + ".true", {"wheel_radius_left_pct", "wheel_radius_right_pct", "baseline_pct", "sonars"},
                  errors);
        for (const char* k : {"wheel_radius_left_pct", "wheel_radius_right_pct", "baseline_pct"})
          if (t[k] && std::abs(t[k].as<double>()) >= 50) errors->Add(where + ".true." + k, "implausible (>= 50 %)");
        if (t["sonars"]) {
          for (size_t j = 0; j < t["sonars"].size(); ++j) {
            const YAML::Node so = t["sonars"][j];
            const std::string sw = where + ".true.sonars[" + std::to_string(j) + "]";
            CheckKeys(so, sw, {"index", "dx_m", "dy_m", "dtheta_deg"}, errors);
            if (!so["index"]) errors->Add(sw + ".index", "missing");
            else robot.offset_sonars.push_back(so["index"].as<int>());
          }
        }
      }
      w->robots.push_back(robot);
    }
  } catch (const YAML::Exception& e) {
    errors->Add("", std::string("bad value: ") + e.what());
    return false;
  }
  return true;
}

// ROS map_server YAML + image; trinary/scale thresholds as map_server applies them.
bool ReadMap(const std::string& yaml_path, Map* map, Errors* errors) {
  try {
    const YAML::Node y = YAML::LoadFile(yaml_path);
    CheckKeys(y, yaml_path, {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode",
               "sonarfleet_format_version"},
              errors);
    for (const char* k : {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"})
      if (!y[k]) {
        errors->Add(yaml_path, std::string("missing key '") + k + "'");
        return false;
      }
    if (y["sonarfleet_format_version"] && y["sonarfleet_format_version"].as<int>() != 1)
      errors->Add(yaml_path, "sonarfleet_format_version must be 1");
    const std::string mode = y["mode"] ? y["mode"].as<std::string>() : "trinary";
    if (mode != "trinary" && mode != "scale") {
      errors->Add(yaml_path, "mode '" + mode + "' not checked (trinary or scale)");
      return false;
    }
    auto origin = Numbers(y["origin"], 3, yaml_path + ": origin", errors);
    if (origin.size() != 3) return false;
    if (origin[2] != 0.0) {
      errors->Add(yaml_path, "rotated origins are not supported");
      return false;
    }
    map->origin_x = origin[0];
    map->origin_y = origin[1];
    map->resolution = y["resolution"].as<double>();
    const bool negate = y["negate"].as<int>() != 0;
    const double occ = y["occupied_thresh"].as<double>(), fre = y["free_thresh"].as<double>();
    map->image_path = (fs::path(yaml_path).parent_path() / y["image"].as<std::string>()).string();
    map->gray = cv::imread(map->image_path, cv::IMREAD_GRAYSCALE);
    if (map->gray.empty()) {
      errors->Add(yaml_path, "cannot read image " + map->image_path);
      return false;
    }
    map->free = cv::Mat(map->gray.size(), CV_8U);
    map->occupied = cv::Mat(map->gray.size(), CV_8U);
    for (int r = 0; r < map->gray.rows; ++r)
      for (int c = 0; c < map->gray.cols; ++c) {
        const int v = map->gray.at<uint8_t>(r, c);
        const double p = negate ? v / 255.0 : (255 - v) / 255.0;
        map->free.at<uint8_t>(r, c) = p < fre ? kOpen : kBlocked;  // occupied and unknown both block
        map->occupied.at<uint8_t>(r, c) = p > occ ? kOpen : kBlocked;
      }
  } catch (const YAML::Exception& e) {
    errors->Add(yaml_path, std::string("bad map YAML: ") + e.what());
    return false;
  }
  return true;
}

double DistToSegment(const cv::Point2d& p, const Segment& s) {
  const cv::Point2d d = s.b - s.a;
  const double len2 = d.dot(d);
  const double t = len2 > 0 ? std::clamp((p - s.a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return cv::norm(p - (s.a + t * d));
}

// 0 inside the rectangle (under the table is not a valid start either).
double DistToRect(const cv::Point2d& p, const Rect& r) {
  const double dx = std::max({r.min.x - p.x, 0.0, p.x - r.max.x});
  const double dy = std::max({r.min.y - p.y, 0.0, p.y - r.max.y});
  return std::hypot(dx, dy);
}

// Connected regions (8-connected) of a mask, with their bounding boxes and areas.
struct Regions {
  cv::Mat labels;  // CV_32S, 0 = outside every region
  cv::Mat stats;
  int LabelAt(int row, int col) const { return labels.at<int>(row, col); }
  double AreaM2(int label, double res) const { return stats.at<int>(label, cv::CC_STAT_AREA) * res * res; }
  // Cells of the region on the image border: where rays or paths would leave the map.
  int BorderCells(int label) const {
    int n = 0;
    for (int r = 0; r < labels.rows; ++r)
      for (int c = 0; c < labels.cols; ++c)
        if ((r == 0 || c == 0 || r == labels.rows - 1 || c == labels.cols - 1) && labels.at<int>(r, c) == label) ++n;
    return n;
  }
};

Regions FindRegions(const cv::Mat& mask) {
  Regions g;
  cv::Mat centroids;
  cv::connectedComponentsWithStats(mask, g.labels, g.stats, centroids, 8, CV_32S);
  return g;
}

// Distance field and free regions of one map.
struct MapAnalysis {
  cv::Mat dist;  // CV_32F, padded by one blocked cell: cells from each cell centre to the nearest blocked centre
  Regions free;  // free space as the map has it (what rays travel through)
};

MapAnalysis Analyse(const Map& map) {
  MapAnalysis a;
  cv::Mat padded;
  cv::copyMakeBorder(map.free, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(kBlocked));
  cv::distanceTransform(padded, a.dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  a.free = FindRegions(map.free);
  return a;
}

// Where the centre of a disc of radius_m can be without touching a blocked cell, by the
// simulator's rule (sim/engine/fleet_simulator.cc: distance between cell centres minus
// half a cell), and its regions: the space a robot can actually drive through.
Regions FootprintRegions(const Map& map, const MapAnalysis& a, double radius_m) {
  cv::Mat clear_m = a.dist(cv::Rect(1, 1, map.width(), map.height())) * map.resolution - 0.5 * map.resolution;
  cv::Mat mask = clear_m >= radius_m;
  return FindRegions(mask);
}

// Image row and column of the cell holding p; false outside the map.
bool CellOf(const Map& map, const cv::Point2d& p, int* row, int* col) {
  const int cx = static_cast<int>(std::floor((p.x - map.origin_x) / map.resolution));
  const int cy = static_cast<int>(std::floor((p.y - map.origin_y) / map.resolution));
  if (cx < 0 || cy < 0 || cx >= map.width() || cy >= map.height()) return false;
  *row = map.height() - 1 - cy;
  *col = cx;
  return true;
}

// Exact distance (m) from p to the nearest blocked cell (as a square; outside the image
// counts as blocked). The distance transform bounds the window searched.
double MapClearance(const Map& map, const MapAnalysis& a, const cv::Point2d& p) {
  int row = 0, col = 0;
  if (!CellOf(map, p, &row, &col) || map.free.at<uint8_t>(row, col) != kOpen) return 0.0;
  const double res = map.resolution;
  const int cx = col, cy = map.height() - 1 - row;
  const int reach = static_cast<int>(std::ceil(a.dist.at<float>(row + 1, col + 1))) + 2;
  double best = std::numeric_limits<double>::infinity();
  for (int qy = cy - reach; qy <= cy + reach; ++qy)
    for (int qx = cx - reach; qx <= cx + reach; ++qx) {
      const bool inside = qx >= 0 && qy >= 0 && qx < map.width() && qy < map.height();
      if (inside && map.free.at<uint8_t>(map.height() - 1 - qy, qx) == kOpen) continue;
      const double x0 = map.origin_x + qx * res, y0 = map.origin_y + qy * res;
      const double dx = std::max({x0 - p.x, 0.0, p.x - (x0 + res)});
      const double dy = std::max({y0 - p.y, 0.0, p.y - (y0 + res)});
      best = std::min(best, std::hypot(dx, dy));
    }
  return best;
}

struct ModelInfo {
  double radius_m = 0;
  std::set<int> sonars;
};

// Footprint and sonar indices of config/robots/<model>.yaml; false if it cannot be read.
bool ReadModelInfo(const std::string& robots_dir, const std::string& model, ModelInfo* info) {
  try {
    const YAML::Node m = YAML::LoadFile(robots_dir + "/" + model + ".yaml");
    info->radius_m = m["radius_m"].as<double>();
    for (const auto& mount : m["sonar"]["mounts"]) info->sonars.insert(mount["index"].as<int>());
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

void WritePreview(const std::string& dir, const World& w, const Map& map) {
  const int scale = std::max(1, 800 / std::max(map.width(), map.height()));
  cv::Mat img;
  cv::cvtColor(map.gray, img, cv::COLOR_GRAY2BGR);
  for (int r = 0; r < img.rows; ++r)  // trinary rendering: black / white / grey
    for (int c = 0; c < img.cols; ++c)
      if (map.free.at<uint8_t>(r, c) != kOpen)
        img.at<cv::Vec3b>(r, c) = map.occupied.at<uint8_t>(r, c) == kOpen ? cv::Vec3b(0, 0, 0) : cv::Vec3b(190, 190, 190);
      else
        img.at<cv::Vec3b>(r, c) = cv::Vec3b(255, 255, 255);
  cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const double ppm = scale / map.resolution;  // pixels per metre
  auto px = [&](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x - map.origin_x) * ppm)),
                     static_cast<int>(std::lround(img.rows - (p.y - map.origin_y) * ppm)));
  };
  for (const Rect& t : w.tables) cv::rectangle(img, px(t.min), px(t.max), cv::Scalar(200, 120, 40), std::max(1, scale / 2));
  for (const Segment& g : w.glass) cv::line(img, px(g.a), px(g.b), cv::Scalar(230, 200, 0), std::max(2, scale));
  for (const Robot& r : w.robots) {
    const cv::Point2d c(r.x, r.y);
    const double th = r.theta_deg * M_PI / 180.0;
    const int rad = std::max(2, static_cast<int>(std::lround(0.17 * ppm)));
    cv::circle(img, px(c), rad, cv::Scalar(0, 0, 220), cv::FILLED, cv::LINE_AA);
    cv::line(img, px(c), px(c + 0.3 * cv::Point2d(std::cos(th), std::sin(th))), cv::Scalar(0, 0, 0), std::max(1, scale / 2));
    cv::putText(img, r.id, px(c + cv::Point2d(0.22, 0.22)), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 160), 1,
                cv::LINE_AA);
  }
  const std::string out = dir + "/" + w.name + ".png";
  if (!cv::imwrite(out, img, {cv::IMWRITE_PNG_COMPRESSION, 9})) std::cout << "WARNING cannot write " << out << "\n";
}

// Returns the number of failed checks.
int CheckWorld(const std::string& path, const std::string& robots_dir_flag, const std::string& preview_dir) {
  Errors errors(path);
  World w;
  if (!ReadWorld(path, &w, &errors)) return std::max(1, errors.count());
  Map map;
  if (!ReadMap(w.map_yaml, &map, &errors)) return std::max(1, errors.count());
  const std::string robots_dir = robots_dir_flag.empty()
                                     ? (fs::path(path).parent_path() / ".." / "config" / "robots").lexically_normal().string()
                                     : robots_dir_flag;
  const MapAnalysis a = Analyse(map);
  std::printf("%s: map %s, %d x %d cells at %.3f m = %.2f x %.2f m, origin (%.2f, %.2f); %zu glass, %zu tables, %zu robots\n",
              path.c_str(), fs::path(map.image_path).filename().c_str(), map.width(), map.height(), map.resolution,
              map.width() * map.resolution, map.height() * map.resolution, map.origin_x, map.origin_y, w.glass.size(),
              w.tables.size(), w.robots.size());
  int failures = errors.count();
  std::map<double, Regions> footprints;  // by robot radius
  std::set<int> free_regions, footprint_regions;
  for (size_t i = 0; i < w.robots.size(); ++i) {
    const Robot& r = w.robots[i];
    const cv::Point2d p(r.x, r.y);
    const double d_map = MapClearance(map, a, p);
    double d_glass = std::numeric_limits<double>::infinity(), d_table = d_glass, d_robot = d_glass;
    for (const Segment& g : w.glass) d_glass = std::min(d_glass, DistToSegment(p, g));
    for (const Rect& t : w.tables) d_table = std::min(d_table, DistToRect(p, t));
    for (size_t j = 0; j < w.robots.size(); ++j)
      if (j != i) d_robot = std::min(d_robot, std::hypot(w.robots[j].x - r.x, w.robots[j].y - r.y));
    const double clearance = std::min({d_map, d_glass, d_table});
    const char* nearest = clearance == d_map ? "map" : clearance == d_glass ? "glass" : "table";
    std::vector<std::string> problems;
    if (clearance < kMinClearanceM) problems.push_back("clearance below 0.35 m");
    if (d_robot < kMinSpacingM) problems.push_back("closer than 0.5 m to another robot");
    ModelInfo model;
    const bool have_model = ReadModelInfo(robots_dir, r.model, &model);
    if (!have_model) problems.push_back("cannot read model " + robots_dir + "/" + r.model + ".yaml");
    for (int s : r.offset_sonars)
      if (have_model && !model.sonars.count(s)) problems.push_back("true offset for missing sonar " + std::to_string(s));

    // The free region the robot starts in (rays) and the region its footprint can drive in.
    std::string region_text = "not in free space";
    int row = 0, col = 0;
    const int free_label = CellOf(map, p, &row, &col) ? a.free.LabelAt(row, col) : 0;
    if (free_label == 0) {
      problems.push_back("not in free space");
    } else {
      free_regions.insert(free_label);
      char buf[160];
      const int free_border = a.free.BorderCells(free_label);
      int n = std::snprintf(buf, sizeof(buf), "free %.0f m2 %s", a.free.AreaM2(free_label, map.resolution),
                            free_border ? "OPEN" : "closed");
      if (have_model) {
        auto it = footprints.find(model.radius_m);
        if (it == footprints.end()) it = footprints.emplace(model.radius_m, FootprintRegions(map, a, model.radius_m)).first;
        const int fl = it->second.LabelAt(row, col);
        if (fl == 0) {
          problems.push_back("footprint does not fit");
        } else {
          footprint_regions.insert(fl);
          const int fb = it->second.BorderCells(fl);
          std::snprintf(buf + n, sizeof(buf) - n, ", drivable %.0f m2 %s", it->second.AreaM2(fl, map.resolution),
                        fb ? "OPEN" : "closed");
          if (fb) problems.push_back("drivable region reaches the image border");
        }
      }
      region_text = buf;
    }
    std::string verdict = problems.empty() ? "OK" : "FAIL:";
    for (const auto& pr : problems) verdict += " " + pr + ";";
    std::printf("  %-4s %-9s start (%6.2f, %6.2f, %6.1f)  clearance %.3f m (%s)  nearest robot %5.2f m  %s  %s\n",
                r.id.c_str(), r.model.c_str(), r.x, r.y, r.theta_deg, clearance, nearest, d_robot, region_text.c_str(),
                verdict.c_str());
    failures += problems.empty() ? 0 : 1;
  }
  for (int label : free_regions) {
    const int border = a.free.BorderCells(label);
    if (border)
      std::printf("  NOTE the robots' free region touches the image border at %d cells: rays can leave the map there\n",
                  border);
  }
  if (free_regions.size() > 1 || footprint_regions.size() > 1)
    std::printf("  NOTE robots start in %zu free / %zu drivable regions: not all can reach each other\n",
                free_regions.size(), footprint_regions.size());
  if (!preview_dir.empty()) WritePreview(preview_dir, w, map);
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  std::string robots_dir, preview_dir;
  std::vector<std::string> worlds;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--robots-dir" || arg == "--preview-dir") && i + 1 < argc) {
      (arg == "--robots-dir" ? robots_dir : preview_dir) = argv[++i];
    } else if (!arg.empty() && arg[0] == '-') {
      std::cerr << "usage: check_worlds [--robots-dir DIR] [--preview-dir DIR] WORLD.world.yaml...\n";
      return 2;
    } else {
      worlds.push_back(arg);
    }
  }
  if (worlds.empty()) {
    std::cerr << "usage: check_worlds [--robots-dir DIR] [--preview-dir DIR] WORLD.world.yaml...\n";
    return 2;
  }
  int failures = 0;
  for (const auto& w : worlds) failures += CheckWorld(w, robots_dir, preview_dir);
  std::printf("check_worlds: %zu world(s), %d failure(s); min clearance %.2f m, min spacing %.2f m\n", worlds.size(),
              failures, kMinClearanceM, kMinSpacingM);
  return failures == 0 ? 0 : 1;
}

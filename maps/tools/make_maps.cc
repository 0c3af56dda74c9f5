// Generates the synthetic maps and worlds of maps/: classroom, office, calibration and corridor.
// Each gets NAME.png (8-bit grey, ROS map_saver trinary values: 0 occupied, 254 free, 205
// unknown), NAME.yaml (ROS map_server) and NAME.world.yaml (format: maps/README.md).
// The geometry that the map does not show (glass, table tops) and the robot starts are
// defined here next to the walls and legs they must agree with, so edit this file and
// re-run rather than editing the generated files.
//
// Build and run from the repository root (deterministic: two runs give identical files):
//   g++ -std=c++17 -O2 maps/tools/make_maps.cc -o /tmp/make_maps $(pkg-config --cflags --libs opencv4)
//   /tmp/make_maps maps
// then check the robot starts:
//   g++ -std=c++17 -O2 maps/tools/check_worlds.cc -o /tmp/check_worlds $(pkg-config --cflags --libs opencv4 yaml-cpp)
//   /tmp/check_worlds maps/*.world.yaml
//
// All coordinates below are integer centimetres in the map frame, multiples of the 5 cm
// cell, so every wall edge falls on a cell edge and nothing depends on rounding.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cassert>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int kCellCm = 5;  // 0.05 m resolution
constexpr uint8_t kOccupied = 0;
constexpr uint8_t kFree = 254;
constexpr uint8_t kUnknown = 205;
constexpr int kLegCm = 5;  // a 4 cm table leg is one 5 cm cell

// [x0, x1) x [y0, y1), cm, map frame.
struct RectCm {
  int x0, y0, x1, y1;
};

struct PointCm {
  int x, y;
};

struct SonarOffset {
  int index;
  double dx_m, dy_m, dtheta_deg;
};

struct TrueParams {
  double wheel_radius_left_pct = 0, wheel_radius_right_pct = 0, baseline_pct = 0;
  std::vector<SonarOffset> sonars;
};

struct Robot {
  std::string id;
  std::string model;
  double x_m, y_m, theta_deg;
  std::optional<TrueParams> truth;
};

struct Glass {
  double x0_m, y0_m, x1_m, y1_m;
};

struct World {
  std::string name;
  std::string description;
  std::vector<Glass> glass;
  std::vector<RectCm> tables;
  std::vector<Robot> robots;
};

bool OnGrid(int cm) { return cm % kCellCm == 0; }

// An image covering `extent` (cm), initialised to unknown. Row 0 is the top (max y),
// as in ROS map_server images.
class Canvas {
 public:
  explicit Canvas(const RectCm& extent) : extent_(extent) {
    assert(OnGrid(extent.x0) && OnGrid(extent.y0) && OnGrid(extent.x1) && OnGrid(extent.y1));
    width_ = (extent.x1 - extent.x0) / kCellCm;
    height_ = (extent.y1 - extent.y0) / kCellCm;
    image_ = cv::Mat(height_, width_, CV_8UC1, cv::Scalar(kUnknown));
  }

  // Fills the cells covering r exactly.
  void Fill(const RectCm& r, uint8_t value) {
    assert(OnGrid(r.x0) && OnGrid(r.y0) && OnGrid(r.x1) && OnGrid(r.y1));
    assert(r.x0 < r.x1 && r.y0 < r.y1);
    const int c0 = (r.x0 - extent_.x0) / kCellCm, c1 = (r.x1 - extent_.x0) / kCellCm - 1;
    const int cy0 = (r.y0 - extent_.y0) / kCellCm, cy1 = (r.y1 - extent_.y0) / kCellCm - 1;
    cv::rectangle(image_, cv::Point(c0, Row(cy1)), cv::Point(c1, Row(cy0)), cv::Scalar(value), cv::FILLED,
                  cv::LINE_8);
  }

  // Fills a polygon (vertices in cm); pixel centres inside are filled, no antialiasing.
  void FillPolygon(const std::vector<PointCm>& vertices, uint8_t value) {
    constexpr int kShift = 2;  // quarter-pixel vertex precision
    std::vector<cv::Point> pts;
    for (const PointCm& v : vertices) pts.push_back(ToSubpixel(v, kShift));
    const cv::Point* data = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::fillPoly(image_, &data, &n, 1, cv::Scalar(value), cv::LINE_8, kShift);
  }

  // A straight wall of the given thickness between two points (cm).
  void Line(const PointCm& a, const PointCm& b, int thickness_cm, uint8_t value) {
    cv::line(image_, ToPixel(a), ToPixel(b), cv::Scalar(value), std::max(1, thickness_cm / kCellCm), cv::LINE_8);
  }

  const cv::Mat& image() const { return image_; }
  double origin_x_m() const { return extent_.x0 / 100.0; }
  double origin_y_m() const { return extent_.y0 / 100.0; }

 private:
  int Row(int cy) const { return height_ - 1 - cy; }
  // OpenCV's integer coordinates are pixel centres; a cell edge is at -0.5.
  cv::Point ToSubpixel(const PointCm& p, int shift) const {
    const double u = (p.x - extent_.x0) / static_cast<double>(kCellCm) - 0.5;
    const double v = height_ - (p.y - extent_.y0) / static_cast<double>(kCellCm) - 0.5;
    return cv::Point(static_cast<int>(std::lround(u * (1 << shift))), static_cast<int>(std::lround(v * (1 << shift))));
  }
  cv::Point ToPixel(const PointCm& p) const {
    return cv::Point((p.x - extent_.x0) / kCellCm, Row((p.y - extent_.y0) / kCellCm));
  }

  RectCm extent_;
  int width_ = 0, height_ = 0;
  cv::Mat image_;
};

// A table: its top goes to the world's `tables:` (sonar sees it, the laser passes
// under), its legs are one-cell obstacles at the corners (and mid-span for long tops).
void AddTable(Canvas* canvas, World* world, const RectCm& top) {
  world->tables.push_back(top);
  std::vector<int> xs{top.x0, top.x1 - kLegCm}, ys{top.y0, top.y1 - kLegCm};
  auto mid = [](int a, int b) { return (a + b) / 2 / kCellCm * kCellCm; };
  if (top.x1 - top.x0 > 200) xs.push_back(mid(top.x0, top.x1));
  if (top.y1 - top.y0 > 200) ys.push_back(mid(top.y0, top.y1));
  for (int x : xs)
    for (int y : ys)
      if (x == xs[0] || x == xs[1] || y == ys[0] || y == ys[1])  // legs on the rim only
        canvas->Fill({x, y, x + kLegCm, y + kLegCm}, kOccupied);
}

// Glass across a wall opening: the map (what the laser sees) is free there, the glass
// pane is a segment along the opening's long axis, in the middle of the wall.
void AddGlass(Canvas* canvas, World* world, const RectCm& opening) {
  canvas->Fill(opening, kFree);
  const double x0 = opening.x0 / 100.0, x1 = opening.x1 / 100.0, y0 = opening.y0 / 100.0, y1 = opening.y1 / 100.0;
  if (opening.x1 - opening.x0 >= opening.y1 - opening.y0)
    world->glass.push_back({x0, (y0 + y1) / 2, x1, (y0 + y1) / 2});
  else
    world->glass.push_back({(x0 + x1) / 2, y0, (x0 + x1) / 2, y1});
}

// A regular octagon (a round pillar) of circumradius r_cm centred at c.
void AddPillar(Canvas* canvas, const PointCm& c, int r_cm) {
  std::vector<PointCm> v;
  for (int i = 0; i < 8; ++i) {
    const double a = (i + 0.5) * M_PI / 4;
    v.push_back({c.x + static_cast<int>(std::lround(r_cm * std::cos(a))),
                 c.y + static_cast<int>(std::lround(r_cm * std::sin(a)))});
  }
  canvas->FillPolygon(v, kOccupied);
}

// Shortest decimal that round-trips at the precision we use (mm, 0.1 deg): stable text.
std::string Num(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s += "0";
  }
  if (s == "-0.0") s = "0.0";
  return s;
}

std::string M(double v) { return Num(v, 3); }

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "make_maps: cannot write " << path << "\n";
    return false;
  }
  return true;
}

bool WriteMap(const std::string& dir, const std::string& name, const Canvas& canvas) {
  // 8-bit grey PNG (map_server reads it like PGM; a fraction of the size).
  const std::string png = dir + "/" + name + ".png";
  if (!cv::imwrite(png, canvas.image(), {cv::IMWRITE_PNG_COMPRESSION, 9})) {
    std::cerr << "make_maps: cannot write " << png << "\n";
    return false;
  }
  std::ostringstream y;
  y << "# ROS map_server map; generated by maps/tools/make_maps.cc (edit that, not this).\n"
    << "image: " << name << ".png\n"
    << "resolution: " << M(kCellCm / 100.0) << "\n"
    << "origin: [" << M(canvas.origin_x_m()) << ", " << M(canvas.origin_y_m()) << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: 0.65\n"
    << "free_thresh: 0.196\n"
    << "mode: trinary\n"
    << "sonarfleet_format_version: 1  # ignored by map_server; see core/io/map_io.h\n";
  return WriteFile(dir + "/" + name + ".yaml", y.str());
}

bool WriteWorld(const std::string& dir, const World& w) {
  std::ostringstream y;
  y << "# sonarfleet world (format: maps/README.md); generated by maps/tools/make_maps.cc\n"
    << "# (edit that and re-run, then check with maps/tools/check_worlds.cc).\n"
    << "format_version: 1\n"
    << "name: " << w.name << "\n"
    << "description: \"" << w.description << "\"\n"
    << "map: " << w.name << ".yaml\n";
  if (!w.glass.empty()) {
    y << "glass:\n";
    for (const Glass& g : w.glass)
      y << "  - {from: [" << M(g.x0_m) << ", " << M(g.y0_m) << "], to: [" << M(g.x1_m) << ", " << M(g.y1_m)
        << "]}\n";
  }
  if (!w.tables.empty()) {
    y << "tables:\n";
    for (const RectCm& t : w.tables)
      y << "  - {min: [" << M(t.x0 / 100.0) << ", " << M(t.y0 / 100.0) << "], max: [" << M(t.x1 / 100.0) << ", "
        << M(t.y1 / 100.0) << "]}\n";
  }
  y << "robots:\n";
  for (const Robot& r : w.robots) {
    y << "  - id: " << r.id << "\n"
      << "    model: " << r.model << "\n"
      << "    start: [" << M(r.x_m) << ", " << M(r.y_m) << ", " << Num(r.theta_deg, 1) << "]\n";
    if (r.truth) {
      const TrueParams& t = *r.truth;
      y << "    true:\n"
        << "      wheel_radius_left_pct: " << Num(t.wheel_radius_left_pct, 2) << "\n"
        << "      wheel_radius_right_pct: " << Num(t.wheel_radius_right_pct, 2) << "\n"
        << "      baseline_pct: " << Num(t.baseline_pct, 2) << "\n";
      if (!t.sonars.empty()) {
        y << "      sonars:\n";
        for (const SonarOffset& s : t.sonars)
          y << "        - {index: " << s.index << ", dx_m: " << M(s.dx_m) << ", dy_m: " << M(s.dy_m)
            << ", dtheta_deg: " << Num(s.dtheta_deg, 1) << "}\n";
      }
    }
  }
  return WriteFile(dir + "/" + w.name + ".world.yaml", y.str());
}

// ---------------------------------------------------------------------------------------
// classroom: 12 x 8 m room, x in [0, 12], y in [0, 8]; the front (whiteboard, teacher's
// desk) is the west wall. A 2.2 m corridor stub runs along the south wall, closed at both
// ends (the rest of the building is not modelled). The south wall has the front door
// (open), a 4 m floor-to-ceiling glass partition and a closed glass rear door.
bool MakeClassroom(const std::string& dir) {
  World w;
  w.name = "classroom";
  w.description =
      "12 x 8 m classroom: 4 rows of 3 student desks (legs in the map, tops in tables), teacher's desk, cabinet, "
      "bookshelf, pillar; south wall with a door, a glass partition and a glass door onto a closed corridor stub";
  Canvas c({-70, -310, 1270, 870});
  c.Fill({-20, -260, 1220, 820}, kOccupied);  // building shell: 20 cm walls
  c.Fill({0, 0, 1200, 800}, kFree);           // classroom
  c.Fill({0, -240, 1200, -20}, kFree);        // corridor stub
  c.Fill({80, -20, 180, 0}, kFree);           // front door, 1.0 m, open
  AddGlass(&c, &w, {400, -20, 800, 0});       // glass partition onto the corridor
  AddGlass(&c, &w, {1020, -20, 1120, 0});     // rear door: glass, closed

  AddTable(&c, &w, {140, 320, 220, 480});  // teacher's desk, 0.8 x 1.6 m
  // Student desks 0.6 x 1.2 m: rows 1.0 m apart (x), columns with 1.1 m aisles (y).
  for (int x : {340, 500, 660, 820})
    for (int y : {110, 340, 570}) AddTable(&c, &w, {x, y, x + 60, y + 120});
  c.Fill({1140, 480, 1200, 700}, kOccupied);  // cabinet against the back wall
  c.Fill({900, 760, 1140, 800}, kOccupied);   // bookshelf, north wall, back corner
  AddPillar(&c, {1030, 390}, 20);             // round pillar, 0.4 m

  const TrueParams t0{2.0, -1.5, 3.0, {{0, 0.01, -0.005, 3.0}}};
  const TrueParams t1{-3.0, 1.0, -2.0, {{2, 0.0, 0.0, -4.0}, {5, -0.02, 0.01, 0.0}}};
  const TrueParams t2{4.5, 4.0, 1.5, {}};
  const TrueParams t3{0.5, -4.8, -4.5, {{7, 0.03, 0.0, 5.0}, {3, 0.0, -0.015, -2.0}}};
  w.robots = {
      {"r0", "default", 0.9, 6.4, 0.0, t0},      // front, north-west
      {"r1", "default", 2.8, 1.6, 90.0, t1},     // between teacher's desk and row 1
      {"r2", "default", 4.5, 2.85, 0.0, t2},     // aisle crossing, rows 1-2
      {"r3", "default", 6.1, 5.15, 180.0, t3},   // aisle crossing, rows 2-3
      {"r4", "default", 7.7, 0.55, 0.0, {}},     // south aisle, by the glass partition
      {"r5", "default", 10.0, 6.2, -90.0, {}},   // back of the room
      {"r6", "default", 11.0, 1.8, 90.0, {}},    // back of the room, by the glass door
      {"r7", "default", 6.0, -1.3, 0.0, {}},     // corridor stub
  };
  return WriteMap(dir, w.name, c) && WriteWorld(dir, w);
}

// ---------------------------------------------------------------------------------------
// office: a 40 x 40 m university department floor, x, y in [0, 40]. A ring corridor
// (2.2 m) with offices (5 m deep, doors 0.9 m) on the outside, four meeting rooms in the
// corners, and a 25 x 25 m core cut by a 2.2 m cross corridor: the open lab (south),
// seminar room, restrooms, stair/lift shaft and lounge (north). Glass doors: the lab's
// double door, the seminar room's side door and the lounge's door.

// Maps a rectangle given in an office's local frame (u along the corridor wall from the
// room's start, v from the building's outer wall inwards) to the map frame.
enum class Side { kSouth, kNorth, kWest, kEast };

RectCm Local(Side side, int start, const RectCm& r) {
  switch (side) {
    case Side::kSouth:
      return {start + r.x0, r.y0, start + r.x1, r.y1};
    case Side::kNorth:
      return {start + r.x0, 4000 - r.y1, start + r.x1, 4000 - r.y0};
    case Side::kWest:
      return {r.y0, start + r.x0, r.y1, start + r.x1};
    case Side::kEast:
      return {4000 - r.y1, start + r.x0, 4000 - r.y0, start + r.x1};
  }
  return r;
}

// One office of width w (cm along the corridor), 5 m deep: the wall to the corridor is
// at v in [500, 515]; door 0.9 m near the far end, desk at the window, shelf at the side.
void AddOffice(Canvas* c, World* w, Side side, int start, int width) {
  c->Fill(Local(side, start, {0, 0, width, 500}), kFree);
  c->Fill(Local(side, start, {width - 130, 500, width - 40, 515}), kFree);  // door
  AddTable(c, w, Local(side, start, {40, 25, 200, 105}));                   // desk 1.6 x 0.8
  c->Fill(Local(side, start, {width - 40, 60, width, 300}), kOccupied);     // bookshelf
}

// A corner meeting room along the south or north wall, 5 m deep; its door (at u_door)
// opens onto the end of the corridor.
void AddMeetingRoom(Canvas* c, World* w, Side side, int start, int width, int u_door) {
  c->Fill(Local(side, start, {0, 0, width, 500}), kFree);
  c->Fill(Local(side, start, {u_door, 500, u_door + 90, 515}), kFree);
  const int u0 = (width - 400) / 2 / kCellCm * kCellCm;
  AddTable(c, w, Local(side, start, {u0, 170, u0 + 400, 330}));  // 4 x 1.6 m meeting table
}

bool MakeOffice(const std::string& dir) {
  World w;
  w.name = "office";
  w.description =
      "40 x 40 m department floor: 2.2 m ring and cross corridors, 22 offices, 4 meeting rooms, open lab, "
      "seminar room, restrooms, lift shaft, lounge; 3 glass doors";
  Canvas c({-80, -80, 4080, 4080});
  c.Fill({-30, -30, 4030, 4030}, kOccupied);  // 30 cm outer walls; interior walls 15 cm

  // Corridors.
  c.Fill({515, 515, 3485, 735}, kFree);     // south
  c.Fill({515, 3265, 3485, 3485}, kFree);   // north
  c.Fill({515, 515, 735, 3485}, kFree);     // west
  c.Fill({3265, 515, 3485, 3485}, kFree);   // east
  c.Fill({735, 1890, 3265, 2110}, kFree);   // cross corridor through the core

  // South and north bands: meeting rooms in the corners, 5 offices of 4.25 m between.
  for (Side side : {Side::kSouth, Side::kNorth}) {
    AddMeetingRoom(&c, &w, side, 0, 885, 600);    // door at x 6.0-6.9 m
    AddMeetingRoom(&c, &w, side, 3100, 900, 210);  // door at x 33.1-34.0 m
    for (int x = 900; x < 3100; x += 440) AddOffice(&c, &w, side, x, 425);
  }
  // West and east bands: 6 offices of 4.8 m, y from 5.15 to 34.85 m.
  for (Side side : {Side::kWest, Side::kEast})
    for (int y = 515; y < 3485; y += 495) AddOffice(&c, &w, side, y, y + 495 >= 3485 ? 495 : 480);

  // Lab: 25 x 11.25 m, two doors to the south corridor, glass double door to the cross corridor.
  c.Fill({750, 750, 3250, 1875}, kFree);
  c.Fill({1000, 735, 1100, 750}, kFree);
  c.Fill({2900, 735, 3000, 750}, kFree);
  AddGlass(&c, &w, {1910, 1875, 2090, 1890});
  for (int x0 : {950, 1800, 2600}) {  // benches on solid cabinets, 2 rows
    const int x1 = x0 == 1800 ? 2200 : x0 + 450;
    c.Fill({x0, 1000, x1, 1120}, kOccupied);
    c.Fill({x0, 1550, x1, 1670}, kOccupied);
  }
  AddPillar(&c, {1600, 1310}, 20);  // structural columns
  AddPillar(&c, {2400, 1310}, 20);
  AddTable(&c, &w, {1000, 1270, 1200, 1350});  // work tables
  AddTable(&c, &w, {2700, 1270, 2900, 1350});
  // Server closet across the lab's north-east corner: a diagonal 15 cm wall, never seen inside.
  c.FillPolygon({{3250, 1875}, {3250, 1575}, {2950, 1875}}, kUnknown);
  c.Line({3250, 1575}, {2950, 1875}, 15, kOccupied);

  // Seminar room: 9.5 x 11.25 m, door from the cross corridor, glass door to the west corridor.
  c.Fill({750, 2125, 1700, 3250}, kFree);
  c.Fill({850, 2110, 950, 2125}, kFree);
  AddGlass(&c, &w, {735, 2900, 750, 2990});
  c.Fill({790, 2650, 850, 2750}, kOccupied);  // lectern
  for (int x : {1000, 1220, 1440})
    for (int y : {2350, 2650, 2950}) AddTable(&c, &w, {x, y, x + 60, y + 180});

  // Restrooms (one from the cross corridor, one from the north corridor).
  c.Fill({1715, 2125, 2100, 2680}, kFree);
  c.Fill({1860, 2110, 1950, 2125}, kFree);
  c.Fill({1715, 2695, 2100, 3250}, kFree);
  c.Fill({1860, 3250, 1950, 3265}, kFree);
  // Stairs and lift: walled, never seen inside.
  c.Fill({2115, 2125, 2500, 3250}, kUnknown);
  // Lounge: glass door from the cross corridor, door to the east corridor, kitchen counter.
  c.Fill({2515, 2125, 3250, 3250}, kFree);
  AddGlass(&c, &w, {2700, 2110, 2790, 2125});
  c.Fill({3250, 2800, 3265, 2900}, kFree);
  c.Fill({2515, 3190, 3250, 3250}, kOccupied);
  AddTable(&c, &w, {2700, 2450, 2820, 2570});
  AddTable(&c, &w, {2950, 2450, 3070, 2570});
  AddTable(&c, &w, {2700, 2750, 2820, 2870});

  w.robots = {
      {"r0", "default", 10.0, 6.25, 0.0, {}},     // south corridor
      {"r1", "default", 25.0, 6.25, 180.0, {}},   // south corridor
      {"r2", "default", 6.25, 15.0, 90.0, {}},    // west corridor
      {"r3", "default", 33.75, 27.0, -90.0, {}},  // east corridor
      {"r4", "default", 20.0, 33.75, 0.0, {}},    // north corridor
      {"r5", "default", 14.0, 20.0, 0.0, {}},     // cross corridor
      {"r6", "default", 20.0, 13.3, 90.0, {}},    // lab
      {"r7", "default", 7.6, 2.5, 180.0, {}},     // south-west meeting room
  };
  return WriteMap(dir, w.name, c) && WriteWorld(dir, w);
}

// ---------------------------------------------------------------------------------------
// calibration: a 6 x 5 m empty room, x in [0, 6], y in [0, 5], with straight walls for
// the line fits of the sonar calibration (seed 000 Sec. IV). A closed door in a 10 cm
// niche of the south wall breaks the room's symmetry for the laser scan matcher.
bool MakeCalibration(const std::string& dir) {
  World w;
  w.name = "calibration";
  w.description =
      "6 x 5 m empty room with straight walls for sonar/odometry calibration: the laser reference robot and 2 "
      "sonar robots with true parameters off the nominal model";
  Canvas c({-75, -75, 675, 575});
  c.Fill({-25, -25, 625, 525}, kOccupied);  // 25 cm walls
  c.Fill({0, 0, 600, 500}, kFree);
  c.Fill({100, -10, 200, 0}, kFree);  // closed door in a 10 cm niche

  const TrueParams t0{3.0, -2.0, 4.0, {{0, 0.02, -0.01, 4.0}, {4, -0.015, 0.0, -3.0}}};
  const TrueParams t1{-2.5, -4.0, -3.0, {{1, 0.01, 0.02, 2.0}, {6, 0.0, 0.025, 5.0}}};
  w.robots = {
      {"ref", "reference", 1.2, 2.5, 0.0, {}},
      {"r0", "default", 3.8, 3.4, 180.0, t0},
      {"r1", "default", 3.8, 1.6, 180.0, t1},
  };
  return WriteMap(dir, w.name, c) && WriteWorld(dir, w);
}

// ---------------------------------------------------------------------------------------
// corridor: two rooms of different shapes joined by a 3 m long, 0.7 m wide corridor (one
// robot wide: two robots cannot pass each other in it), for traffic tests: 6 robots, three
// in each room, swap ends. West room 4 x 3.5 m with a bookshelf in a corner, east room
// 3.5 x 4 m with a cabinet in its south-east corner (no symmetry, for sonar localization;
// no thin pillar the sonars miss).
bool MakeCorridor(const std::string& dir) {
  World w;
  w.name = "corridor";
  w.description =
      "two rooms (4 x 3.5 m with a bookshelf, 3.5 x 4 m with a cabinet) joined by a 3 m corridor 0.7 m wide (one "
      "robot): 6 robots swap ends";
  Canvas c({-70, -95, 1120, 445});
  c.Fill({-20, -45, 1070, 395}, kOccupied);  // 20 cm walls
  c.Fill({0, 0, 400, 350}, kFree);           // west room
  c.Fill({400, 140, 700, 210}, kFree);       // the corridor, centre line y = 1.75 m
  c.Fill({700, -25, 1050, 375}, kFree);      // east room
  c.Fill({950, -25, 1050, 80}, kOccupied);   // cabinet
  c.Fill({280, 300, 400, 350}, kOccupied);  // bookshelf in the west room's north-east corner
  // Starts well away from the walls, which the sonars miss at grazing angles while the
  // robots explore to localize.
  w.robots = {
      {"r0", "default", 1.2, 0.9, 0.0, {}},   {"r1", "default", 1.2, 1.75, 0.0, {}},
      {"r2", "default", 1.2, 2.6, 0.0, {}},   {"r3", "default", 9.4, 3.0, 180.0, {}},
      {"r4", "default", 9.4, 2.0, 180.0, {}}, {"r5", "default", 8.4, 0.6, 180.0, {}},
  };
  return WriteMap(dir, w.name, c) && WriteWorld(dir, w);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_maps OUTPUT_DIR   (normally: make_maps maps)\n";
    return 2;
  }
  const std::string dir = argv[1];
  const bool ok = MakeClassroom(dir) && MakeOffice(dir) && MakeCalibration(dir) && MakeCorridor(dir);
  if (!ok) return 1;
  std::cout << "make_maps: wrote classroom, office, calibration and corridor (.png, .yaml, .world.yaml) to " << dir << "\n";
  return 0;
}

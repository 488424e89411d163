// gnuplot figures of a scenario's runs (see sim/report/plots.hpp).
#include "sim/report/plots.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numbers>
#include <variant>

#include "hal/base/enum_names.hpp"
#include "sim/report/replay.hpp"

namespace sim::report {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string value(double v) {
  if (!std::isfinite(v)) {
    return "NaN";  // gnuplot: undefined point
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

const char* title_of(Planner p) {
  static constexpr hal::EnumNames<Planner::kRrt> kTitles{"IVPF", "VPF", "informed RRT*"};
  return kTitles.name(p, "IVPF");
}

// ---- arm snapshots: shapes as gnuplot surfaces (grid blocks, one data set per surface) ----

constexpr double kPi = std::numbers::pi;

// Colour indices of the snapshot palette: links 1..6, then static and moving obstacles.
constexpr int kStaticColour = 6;
constexpr int kMovingColour = 7;

// Two unit vectors orthogonal to w (unit) and to each other.
void basis(const Vec3& w, Vec3& u, Vec3& v) {
  const Vec3 a = std::abs(w.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  u = w.cross(a).normalized();
  v = w.cross(u);
}

struct Bounds {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void add(const Vec3& p) {
    if (p.allFinite()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
};

// Rows of points: a surface of revolution around the axis from `a` along w, given as (axial
// offset, radius) pairs. Each row is one gnuplot scan; the data set ends with two blank lines.
void write_revolution(std::ostream& f, const Vec3& a, const Vec3& w,
                      const std::vector<std::array<double, 2>>& profile, int colour, Bounds& bounds) {
  Vec3 u;
  Vec3 v;
  basis(w, u, v);
  constexpr int kSegments = 20;
  for (const auto& pr : profile) {
    for (int j = 0; j <= kSegments; ++j) {
      const double phi = 2.0 * kPi * j / kSegments;
      const Vec3 p = a + pr[0] * w + pr[1] * (std::cos(phi) * u + std::sin(phi) * v);
      bounds.add(p);
      f << value(p.x()) << ' ' << value(p.y()) << ' ' << value(p.z()) << ' ' << colour << '\n';
    }
    f << '\n';
  }
  f << '\n';
}

// Writes one shape as gnuplot surfaces; returns how many data sets it wrote.
int write_shape_surfaces(std::ostream& f, const ivpf::geometry::Shape& shape, int colour, Bounds& bounds) {
  using ivpf::geometry::Box;
  using ivpf::geometry::Capsule;
  using ivpf::geometry::Sphere;
  constexpr int kCap = 6;
  std::vector<std::array<double, 2>> profile;
  if (const auto* c = std::get_if<Capsule>(&shape)) {
    const Vec3 axis = c->b - c->a;
    const double len = axis.norm();
    const Vec3 w = len > 1e-12 ? Vec3(axis / len) : Vec3(Vec3::UnitZ());
    for (int i = 0; i <= kCap; ++i) {  // the cap at a, from its pole to the rim
      const double th = 0.5 * kPi * (1.0 - static_cast<double>(i) / kCap);
      profile.push_back({-c->radius * std::sin(th), c->radius * std::cos(th)});
    }
    for (int i = 0; i <= kCap; ++i) {  // the cap at b, from the rim to its pole
      const double th = 0.5 * kPi * static_cast<double>(i) / kCap;
      profile.push_back({len + c->radius * std::sin(th), c->radius * std::cos(th)});
    }
    write_revolution(f, c->a, w, profile, colour, bounds);
    return 1;
  }
  if (const auto* sp = std::get_if<Sphere>(&shape)) {
    for (int i = 0; i <= 2 * kCap; ++i) {
      const double th = kPi * static_cast<double>(i) / (2 * kCap);
      profile.push_back({-sp->radius * std::cos(th), sp->radius * std::sin(th)});
    }
    write_revolution(f, sp->center, Vec3::UnitZ(), profile, colour, bounds);
    return 1;
  }
  if (const auto* b = std::get_if<Box>(&shape)) {
    // Six faces, each a 2 x 2 grid.
    int n = 0;
    for (int axis = 0; axis < 3; ++axis) {
      for (double side : {-1.0, 1.0}) {
        const int i1 = (axis + 1) % 3;
        const int i2 = (axis + 2) % 3;
        for (double s1 : {-1.0, 1.0}) {
          for (double s2 : {-1.0, 1.0}) {
            Vec3 local = Vec3::Zero();
            local[axis] = side * b->half_extents[axis];
            local[i1] = s1 * b->half_extents[i1];
            local[i2] = s2 * b->half_extents[i2];
            const Vec3 p = b->center + b->rotation * local;
            bounds.add(p);
            f << value(p.x()) << ' ' << value(p.y()) << ' ' << value(p.z()) << ' ' << colour << '\n';
          }
          f << '\n';
        }
        f << '\n';
        ++n;
      }
    }
    return n;
  }
  return 0;
}

// The instants of a run's snapshots: five, evenly spaced over the run, one of the inner three
// moved to the closest approach (smallest d_min) so that the figure shows it.
std::vector<std::size_t> snapshot_indices(const RunResult& r) {
  const std::size_t n = r.series.size();
  std::vector<std::size_t> idx;
  if (n == 0) {
    return idx;
  }
  constexpr int kSnapshots = 5;
  for (int i = 0; i < kSnapshots; ++i) {
    idx.push_back(static_cast<std::size_t>(std::lround(static_cast<double>(n - 1) * i / (kSnapshots - 1))));
  }
  std::size_t closest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (r.series[i].d_min < r.series[closest].d_min) {
      closest = i;
    }
  }
  std::size_t replace = 1;
  for (std::size_t k = 1; k + 1 < idx.size(); ++k) {
    const auto dist = [&](std::size_t i) { return i > closest ? i - closest : closest - i; };
    if (dist(idx[k]) < dist(idx[replace])) {
      replace = k;
    }
  }
  if (closest != 0 && closest != n - 1) {
    idx[replace] = closest;
  }
  std::sort(idx.begin(), idx.end());
  idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
  return idx;
}

}  // namespace

const std::string& gnuplot_terminal() {
  static const std::string terminal = [] {
    std::string t;
    FILE* p = popen("gnuplot -e 'set terminal' 2>&1", "r");
    if (p == nullptr) {
      return t;
    }
    std::string text;
    char buf[512];
    while (std::fgets(buf, sizeof buf, p) != nullptr) {
      text += buf;
    }
    const int rc = pclose(p);
    if (rc != 0 || text.find("Available terminal types") == std::string::npos) {
      return t;
    }
    t = text.find("pngcairo") != std::string::npos ? "pngcairo" : "png";
    return t;
  }();
  return terminal;
}

hal::Result<> write_plots(const Scenario& s, const std::vector<RunResult>& runs, const std::string& dir,
                          PlotFiles& files, std::string& warning) {
  files = PlotFiles{};
  warning.clear();
  const std::string base = dir + "/" + s.name;
  // Time series: t d0 d1 d2 ee_x ee_y ee_z.
  std::vector<std::string> names;
  for (const RunResult& r : runs) {
    const std::string name = s.name + "_" + to_string(r.planner) + ".dat";
    std::ofstream f(dir + "/" + name);
    if (!f) {
      return hal::failure(dir + "/" + name + ": cannot write");
    }
    f << "# " << s.name << ", " << to_string(r.planner) << ": t[s] d0[m] d1[m] d2[m] ee_x ee_y ee_z\n";
    for (const Sample& x : r.series) {
      f << value(x.t) << ' ' << value(x.d0) << ' ' << value(x.d1) << ' ' << value(x.d2) << ' '
        << value(x.ee.x()) << ' ' << value(x.ee.y()) << ' ' << value(x.ee.z()) << '\n';
    }
    names.push_back(name);
    files.data.push_back(dir + "/" + name);
  }
  // The snapshots' surfaces: every arm body and obstacle at each instant, one data set each.
  const std::string snapshots = s.name + "_snapshots.dat";
  struct Panel {
    std::size_t run = 0;
    std::size_t col = 0;
    bool last_in_row = false;
    double t = 0.0;
    int first = 0;
    int arm_sets = 0;  // the arm's data sets come first, then the obstacles'
    int count = 0;
    bool has_pair = false;
    Vec3 a = Vec3::Zero();
    Vec3 b = Vec3::Zero();
    std::string label;
  };
  std::vector<Panel> panels;
  Bounds snap_bounds;
  {
    std::ofstream f(dir + "/" + snapshots);
    if (!f) {
      return hal::failure(dir + "/" + snapshots + ": cannot write");
    }
    f << "# " << s.name << ": arm bodies and obstacles at the snapshot instants: x y z colour "
         "(0-5: links 1-6, 6: static obstacle, 7: moving obstacle); one data set per surface\n";
    const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
    int sets = 0;
    snap_bounds.add(s.target.position);
    for (std::size_t ri = 0; ri < runs.size(); ++ri) {
      const RunResult& r = runs[ri];
      for (const Sample& x : r.series) {
        snap_bounds.add(x.ee);
      }
      const std::vector<std::size_t> idx = snapshot_indices(r);
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const Sample& x = r.series[idx[k]];
        Panel pn;
        pn.run = ri;
        pn.col = k;
        pn.last_in_row = k + 1 == idx.size();
        pn.t = x.t;
        pn.first = sets;
        const std::vector<ivpf::geometry::Shape> arm = arm_bodies_at(robot, x.q);
        for (std::size_t b = 0; b < arm.size(); ++b) {
          sets += write_shape_surfaces(f, arm[b], (robot.bodies[b].link - 1) % 6, snap_bounds);
        }
        pn.arm_sets = sets - pn.first;
        ClosestPair best;
        best.distance = std::numeric_limits<double>::infinity();
        std::string best_name;
        for (const ScenarioObstacle& o : s.obstacles) {
          const ivpf::geometry::Shape shape = obstacle_shape_at(o, x.t);
          const bool moving = o.velocity.norm() > 0.0 || !o.waypoints.empty();
          sets += write_shape_surfaces(f, shape, moving ? kMovingColour : kStaticColour, snap_bounds);
          const ClosestPair c = closest_pair(arm, shape);
          if (c.distance < best.distance) {
            best = c;
            best_name = o.name;
          }
        }
        pn.count = sets - pn.first;
        pn.has_pair = best.body >= 0 && best.distance > 0.0;
        pn.a = best.on_arm;
        pn.b = best.on_obstacle;
        char buf[160];
        if (best.body >= 0) {
          std::snprintf(buf, sizeof buf, "%.1f cm: %s (link %d) - %s", 100.0 * best.distance,
                        robot.bodies[static_cast<std::size_t>(best.body)].name,
                        robot.bodies[static_cast<std::size_t>(best.body)].link, best_name.c_str());
        } else {
          std::snprintf(buf, sizeof buf, "-");
        }
        pn.label = buf;
        if (pn.count > 0) {
          panels.push_back(pn);
        }
      }
    }
    const Vec3 pad = Vec3::Constant(0.03);
    snap_bounds.lo -= pad;
    snap_bounds.hi += pad;
    snap_bounds.lo.z() = std::min(snap_bounds.lo.z(), 0.0);
    files.data.push_back(dir + "/" + snapshots);
  }
  const std::string& term = gnuplot_terminal();
  const std::string terminal =
      term == "png" ? "png size 1500,450" : "pngcairo size 1500,450 font ',10'";
  const std::string snap_size = "1750," + std::to_string(60 + 380 * std::max<std::size_t>(1, runs.size()));
  const std::string terminal_3d =
      term == "png" ? "png size " + snap_size : "pngcairo size " + snap_size + " font ',9'";
  const std::string script = s.name + ".gp";
  {
    std::ofstream g(dir + "/" + script);
    if (!g) {
      return hal::failure(dir + "/" + script + ": cannot write");
    }
    g << "# " << s.name << ": re-render with `gnuplot " << script << "` in this directory.\n"
      << "# Written by ivpf-sim paper; terminal " << (term.empty() ? "pngcairo" : term) << ".\n"
      << "set datafile missing 'NaN'\n"
      << "set terminal " << terminal << "\nset termoption noenhanced\n"
      << "set output '" << s.name << "_distances.png'\n"
      << "set multiplot layout 1," << std::max<std::size_t>(1, runs.size()) << " title '"
      << s.name << ": distances (d0 to target, d1 to " << (s.obstacle_a.empty() ? "-" : s.obstacle_a)
      << ", d2 to " << (s.obstacle_b.empty() ? "-" : s.obstacle_b) << ")'\n"
      << "set xlabel 't (s)'\nset ylabel 'distance (m)'\nset grid\nset key top right\n"
      << "set yrange [0:*]\n";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      g << "set title '" << title_of(runs[i].planner)
        << (runs[i].metrics.planning_failed ? " (planning failed)" : "") << "'\n"
        << "plot '" << names[i] << "' using 1:2 with lines lw 2 title 'd0', \\\n"
        << "     '' using 1:3 with lines lw 2 title 'd1', \\\n"
        << "     '' using 1:4 with lines lw 2 title 'd2'\n";
    }
    g << "unset multiplot\n\n";
    // Snapshots of the arm: one row per planner, one column per instant.
    const std::size_t cols = 5;
    g << "set terminal " << terminal_3d << "\nset termoption noenhanced\n"
      << "set output '" << s.name << "_snapshots.png'\n"
      << "unset grid\nunset key\nunset colorbox\nset view equal xyz\nset view 62, 32\n"
      << "set xrange [" << value(snap_bounds.lo.x()) << ':' << value(snap_bounds.hi.x()) << "]\n"
      << "set yrange [" << value(snap_bounds.lo.y()) << ':' << value(snap_bounds.hi.y()) << "]\n"
      << "set zrange [" << value(snap_bounds.lo.z()) << ':' << value(snap_bounds.hi.z()) << "]\n"
      << "set xyplane at " << value(snap_bounds.lo.z()) << "\n"
      << "set xtics 0.2 offset 0,-0.3\nset ytics 0.2 offset 0,-0.3\nset ztics 0.2\n"
      << "set xlabel 'x (m)' offset 0,-0.8\nset ylabel 'y (m)' offset 0,-0.8\nset zlabel 'z (m)' rotate parallel\n"
      << "set pm3d depthorder lighting primary 0.5 specular 0.15\nset pm3d corners2color c1\n"
      << "set palette defined (0 '#4e79a7', 1 '#59a14f', 2 '#9c755f', 3 '#76b7b2', 4 '#edc948', "
         "5 '#b07aa1', 6 '#a0a8b8', 7 '#e8684a')\nset cbrange [0:7]\n"
      << "set multiplot layout " << std::max<std::size_t>(1, runs.size()) << ',' << cols << " title \""
      << s.name << ": the arm at five instants (one row per planner), obstacles where they are at "
         "that instant\\nlinks 1-6: blue, green, brown, teal, yellow, purple; obstacles: grey "
         "static, orange moving; black: tool path so far; green circle: target; red: closest pair "
         "(d_min)\"\n";
    for (const Panel& pn : panels) {
      g << "set title \"" << title_of(runs[pn.run].planner) << ", t = " << value(pn.t) << " s\\n"
        << "d_min " << pn.label << "\"\n"
        << "unset arrow\nunset label\n"
        << "set label 1 '' at " << value(s.target.position.x()) << ',' << value(s.target.position.y())
        << ',' << value(s.target.position.z()) << " point pt 6 ps 1.5 lw 2 lc rgb '#2ca02c' front\n";
      if (pn.has_pair) {
        g << "set arrow 1 from " << value(pn.a.x()) << ',' << value(pn.a.y()) << ',' << value(pn.a.z())
          << " to " << value(pn.b.x()) << ',' << value(pn.b.y()) << ',' << value(pn.b.z())
          << " nohead lw 2.5 lc rgb '#d00000' front\n";
      }
      // The arm opaque, the obstacles see-through (a body behind a wall stays visible).
      g << "splot for [i=" << pn.first << ':' << pn.first + pn.arm_sets - 1 << "] '" << snapshots
        << "' index i using 1:2:3:4 with pm3d, \\\n";
      if (pn.count > pn.arm_sets) {
        g << "      for [i=" << pn.first + pn.arm_sets << ':' << pn.first + pn.count - 1 << "] '"
          << snapshots << "' index i using 1:2:3:4 with pm3d fs transparent solid 0.45, \\\n";
      }
      g << "      '" << names[pn.run]
        << "' using 5:6:($1 <= " << value(pn.t) << " ? $7 : NaN) with lines lw 1.5 lc rgb '#111111'\n";
      if (pn.last_in_row) {
        for (std::size_t k = pn.col + 1; k < cols; ++k) {
          g << "set multiplot next\n";
        }
      }
    }
    g << "unset multiplot\n";
    files.script = dir + "/" + script;
  }
  if (term.empty()) {
    warning = "gnuplot not found (Debian package gnuplot-nox, scripts/install-deps): figures "
              "skipped; data and " + script + " written to " + dir;
    return {};
  }
  const std::string cmd =
      "cd " + shell_quote(dir) + " && gnuplot " + shell_quote(script) + " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    return hal::failure("gnuplot failed on " + dir + "/" + script);
  }
  files.images.push_back(base + "_distances.png");
  files.images.push_back(base + "_snapshots.png");
  return {};
}

}  // namespace sim::report

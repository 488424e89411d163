// gnuplot figures of a scenario's runs (see sim/plots.hpp).
#include "sim/plots.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace sim {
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
  switch (p) {
    case Planner::kRrt:
      return "informed RRT*";
    case Planner::kVpf:
      return "VPF";
    case Planner::kIvpf:
      break;
  }
  return "IVPF";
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

bool write_plots(const Scenario& s, const std::vector<RunResult>& runs, const std::string& dir,
                 PlotFiles& files, std::string& warning, std::string& error) {
  files = PlotFiles{};
  warning.clear();
  const std::string base = dir + "/" + s.name;
  // Time series: t d0 d1 d2 ee_x ee_y ee_z.
  std::vector<std::string> names;
  for (const RunResult& r : runs) {
    const std::string name = s.name + "_" + to_string(r.planner) + ".dat";
    std::ofstream f(dir + "/" + name);
    if (!f) {
      error = dir + "/" + name + ": cannot write";
      return false;
    }
    f << "# " << s.name << ", " << to_string(r.planner) << ": t[s] d0[m] d1[m] d2[m] ee_x ee_y ee_z\n";
    for (const Sample& x : r.series) {
      f << value(x.t) << ' ' << value(x.d0) << ' ' << value(x.d1) << ' ' << value(x.d2) << ' '
        << value(x.ee.x()) << ' ' << value(x.ee.y()) << ' ' << value(x.ee.z()) << '\n';
    }
    names.push_back(name);
    files.data.push_back(dir + "/" + name);
  }
  const std::string obstacles = s.name + "_obstacles.dat";
  {
    std::ofstream f(dir + "/" + obstacles);
    if (!f) {
      error = dir + "/" + obstacles + ": cannot write";
      return false;
    }
    f << "# obstacles at t = 0: x y z name\n";
    for (const ScenarioObstacle& o : s.obstacles) {
      f << value(o.position.x()) << ' ' << value(o.position.y()) << ' ' << value(o.position.z())
        << " \"" << o.name << "\"\n";
    }
    files.data.push_back(dir + "/" + obstacles);
  }
  const std::string& term = gnuplot_terminal();
  const std::string terminal =
      term == "png" ? "png size 1500,450" : "pngcairo size 1500,450 font ',10'";
  const std::string terminal_3d = term == "png" ? "png size 900,750" : "pngcairo size 900,750 font ',10'";
  const std::string script = s.name + ".gp";
  {
    std::ofstream g(dir + "/" + script);
    if (!g) {
      error = dir + "/" + script + ": cannot write";
      return false;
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
    g << "unset multiplot\n\n"
      << "set terminal " << terminal_3d << "\nset termoption noenhanced\n"
      << "set output '" << s.name << "_path3d.png'\n"
      << "set title '" << s.name << ": end-effector paths (obstacles at t = 0)'\n"
      << "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset zlabel 'z (m)'\nset view equal xyz\n"
      << "set key top left\nunset yrange\nset ticslevel 0\n"
      << "set label 1 'target' at " << value(s.target.position.x()) << ','
      << value(s.target.position.y()) << ',' << value(s.target.position.z())
      << " point pt 3 ps 2 offset 1,1\n"
      << "splot ";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      g << "'" << names[i] << "' using 5:6:7 with lines lw 2 title '" << title_of(runs[i].planner)
        << "', \\\n      ";
    }
    g << "'" << obstacles << "' using 1:2:3 with points pt 7 ps 3 title 'obstacles (t = 0)', \\\n"
      << "      '' using 1:2:3:4 with labels offset 2,2 notitle\n";
    files.script = dir + "/" + script;
  }
  if (term.empty()) {
    warning = "gnuplot not found (Debian package gnuplot-nox, scripts/install-deps): figures "
              "skipped; data and " + script + " written to " + dir;
    return true;
  }
  const std::string cmd =
      "cd " + shell_quote(dir) + " && gnuplot " + shell_quote(script) + " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    error = "gnuplot failed on " + dir + "/" + script;
    return false;
  }
  files.images.push_back(base + "_distances.png");
  files.images.push_back(base + "_path3d.png");
  return true;
}

}  // namespace sim

// The paper's tables 2-5 and their comparison with the simulator's runs.
#include "sim/experiments/paper.hpp"

#include <cmath>
#include <cstdio>

namespace sim::experiments {
namespace {

const RunResult* find_run(const std::vector<RunResult>& runs, Planner p) {
  for (const RunResult& r : runs) {
    if (r.planner == p) {
      return &r;
    }
  }
  return nullptr;
}

std::string num(double v, int decimals) {
  if (!std::isfinite(v)) {
    return "-";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

struct Ours {
  std::string arrived = "-";
  std::string collision = "-";
  std::string time_s = "-";
  std::string min_d1_cm = "-";
  std::string planning_s = "-";
  std::string min_d2_cm = "-";
  std::string final_d0_cm = "-";
  std::string path_m = "-";
};

Ours ours(const RunResult* r) {
  Ours o;
  if (r == nullptr) {
    return o;
  }
  const Metrics& m = r->metrics;
  if (r->planner == Planner::kRrt) {
    o.planning_s = num(m.planning_time_s, 3);
  }
  if (m.planning_failed) {
    o.arrived = "no (plan)";
    return o;
  }
  o.arrived = m.arrived ? "yes" : "no";
  o.collision = m.collision ? "yes" : "no";
  if (m.collision && m.collision_time_s >= 0.0) {
    o.collision += " @" + num(m.collision_time_s, 2);
  }
  o.time_s = m.arrived ? num(m.time_s, 2) : "-";
  o.min_d1_cm = num(100.0 * m.min_d1_m, 2);
  o.min_d2_cm = num(100.0 * m.min_d2_m, 2);
  o.final_d0_cm = num(100.0 * m.final_d0_m, 2);
  o.path_m = num(m.path_length_m, 3);
  return o;
}

void row(std::string& out, const char* label, const std::string& a, const std::string& b,
         const std::string& c, const std::string& d, const std::string& e, const std::string& f) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-22s | %-8s %-12s | %-8s %-12s | %-8s %-12s\n", label,
                a.c_str(), b.c_str(), c.c_str(), d.c_str(), e.c_str(), f.c_str());
  out += buf;
}

}  // namespace

const std::array<PaperTable, 5>& paper_tables() {
  static const std::array<PaperTable, 5> tables = {{
      {"paper_static_1", "Table 2: static obstacles I (two spheres)",
       {"yes", "no", "7.78", "1"}, {"no", "no", "-", "5.1"}, {"yes", "no", "2.9", "1"}},
      {"paper_static_2", "Table 3: static obstacles II (wall + sphere)",
       {"yes", "no", "6.22", "5.9"}, {"no", "no", "-", "0.05"}, {"yes", "no", "6.38", "2.8"}},
      {"paper_dynamic_1", "Table 4: dynamic obstacles I (A moving)",
       {"yes", "yes", "8.9", "0"}, {"yes", "no", "7.5", "5.4"}, {"yes", "no", "2.75", "11.8"}},
      {"paper_dynamic_2", "Table 5: dynamic obstacles II (sphere towards joint 3)",
       {"no", "yes", "-", "0"}, {"yes", "no", "6.1", "2"}, {"yes", "no", "8", "6.9"}},
      {"paper_hardware", "Section 3.5: hardware experiment (wall, 15 deg/s; IVPF only)",
       {"n/a", "n/a", "n/a", "n/a"}, {"n/a", "n/a", "n/a", "n/a"}, {"yes", "no", "-", "2.5"}},
  }};
  return tables;
}

const PaperTable* find_paper_table(const std::string& scenario) {
  for (const PaperTable& t : paper_tables()) {
    if (scenario == t.scenario) {
      return &t;
    }
  }
  return nullptr;
}

std::string format_paper_table(const std::string& scenario, const std::vector<RunResult>& runs,
                               const std::vector<ExtraColumn>& extra) {
  const PaperTable* t = find_paper_table(scenario);
  std::string out;
  out += scenario + (t != nullptr ? std::string(": ") + t->title : std::string(" (not in the paper)")) + "\n";
  const Ours r = ours(find_run(runs, Planner::kRrt));
  const Ours v = ours(find_run(runs, Planner::kVpf));
  const Ours i = ours(find_run(runs, Planner::kIvpf));
  std::vector<Ours> x;
  for (const ExtraColumn& c : extra) {
    Ours o = ours(c.run);
    if (c.run == nullptr) {
      o.arrived = o.collision = o.time_s = o.min_d1_cm = o.min_d2_cm = o.final_d0_cm = o.path_m = "n/a";
      o.planning_s = "";
    }
    x.push_back(o);
  }
  const PaperColumn none{"-", "-", "-", "-"};
  const PaperColumn& pr = t != nullptr ? t->rrt : none;
  const PaperColumn& pv = t != nullptr ? t->vpf : none;
  const PaperColumn& pi = t != nullptr ? t->ivpf : none;
  // The extra columns of the line just written: one value of each (`field` picks it).
  auto more = [&](const auto& field) {
    for (std::size_t k = 0; k < extra.size(); ++k) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " | %-12s", field(k).c_str());
      out.insert(out.size() - 1, buf);
    }
  };
  auto each = [&](std::string Ours::*member) {
    more([&](std::size_t k) { return x[k].*member; });
  };
  row(out, "", "Informed", "RRT*", "VPF", "", "IVPF", "");
  more([](std::size_t) { return std::string("IVPF"); });
  row(out, "", "paper", "ours", "paper", "ours", "paper", "ours");
  more([&](std::size_t k) { return extra[k].label.substr(0, 12); });
  out += "  -----------------------+-----------------------+-----------------------+----------------------";
  for (std::size_t k = 0; k < extra.size(); ++k) {
    out += k + 1 < extra.size() ? "+--------------" : "+-------------";  // " %-12s " wide; the last without its space
  }
  out += "\n";
  row(out, "arrived goal", pr.arrived, r.arrived, pv.arrived, v.arrived, pi.arrived, i.arrived);
  each(&Ours::arrived);
  row(out, "collision", pr.collision, r.collision, pv.collision, v.collision, pi.collision,
      i.collision);
  each(&Ours::collision);
  row(out, "time (s)", pr.time_s, r.time_s, pv.time_s, v.time_s, pi.time_s, i.time_s);
  each(&Ours::time_s);
  row(out, "minimum d1 (cm)", pr.min_d1_cm, r.min_d1_cm, pv.min_d1_cm, v.min_d1_cm, pi.min_d1_cm,
      i.min_d1_cm);
  each(&Ours::min_d1_cm);
  row(out, "RRT* planning (s)", "", r.planning_s, "", "", "", "");
  more([](std::size_t) { return std::string(); });
  row(out, "minimum d2 (cm)", "", r.min_d2_cm, "", v.min_d2_cm, "", i.min_d2_cm);
  each(&Ours::min_d2_cm);
  row(out, "final d0 (cm)", "", r.final_d0_cm, "", v.final_d0_cm, "", i.final_d0_cm);
  each(&Ours::final_d0_cm);
  row(out, "path length (m)", "", r.path_m, "", v.path_m, "", i.path_m);
  each(&Ours::path_m);
  for (const RunResult& run : runs) {
    if (!run.metrics.note.empty()) {
      out += std::string("  note (") + to_string(run.planner) + "): " + run.metrics.note + "\n";
    }
  }
  for (const ExtraColumn& c : extra) {
    if (c.run != nullptr && !c.run->metrics.note.empty()) {
      out += "  note (ivpf, " + c.label + "): " + c.run->metrics.note + "\n";
    }
  }
  return out;
}

}  // namespace sim::experiments

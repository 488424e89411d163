// A run's time series as CSV (see sim/report/series_csv.hpp).
#include "sim/report/series_csv.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "sim/text_file.hpp"

namespace sim::report {

hal::Result<> write_csv(const RunResult& r, const std::string& path) {
  std::ostringstream f;
  f << "t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,ee_x,ee_y,ee_z,d0,d1,d2,d_min,tangential,lambda,v_att,"
       "repulsive_pairs\n";
  char buf[64];
  auto num = [&](double v) {
    if (std::isfinite(v)) {
      std::snprintf(buf, sizeof buf, "%.9g", v);
    } else {
      std::snprintf(buf, sizeof buf, "nan");
    }
    return std::string(buf);
  };
  for (const Sample& s : r.series) {
    f << num(s.t);
    for (int i = 0; i < 6; ++i) f << "," << num(s.q[i]);
    for (int i = 0; i < 6; ++i) f << "," << num(s.qdot[i]);
    f << "," << num(s.ee.x()) << "," << num(s.ee.y()) << "," << num(s.ee.z()) << "," << num(s.d0) << ","
      << num(s.d1) << "," << num(s.d2) << "," << num(s.d_min) << "," << (s.tangential ? 1 : 0) << ","
      << num(s.lambda) << "," << num(s.v_att) << "," << s.repulsive_pairs << "\n";
  }
  return write_text_file(path, f.str());
}

}  // namespace sim::report

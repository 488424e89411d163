// Files written whole (see sim/text_file.hpp).
#include "sim/text_file.hpp"

#include <fstream>

namespace sim {

bool write_text_file(const std::string& path, const std::string& text, std::string& error) {
  std::ofstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": cannot write";
    return false;
  }
  f << text;
  f.close();
  if (!f) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace sim

// Files written whole (see sim/text_file.hpp).
#include "sim/text_file.hpp"

#include <fstream>

namespace sim {

hal::Result<> write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) {
    return hal::Error{path, "", "cannot write"};
  }
  f << text;
  f.close();
  if (!f) {
    return hal::Error{path, "", "write failed"};
  }
  return {};
}

}  // namespace sim

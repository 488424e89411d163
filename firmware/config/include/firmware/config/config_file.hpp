#pragma once
// ivpf-fw's configuration file and --target flag, read into firmware::cycle::Config: YAML through
// yaml-cpp, the controller, safety and route sections through the reader scenario files share
// (parameter_yaml.hpp). Start-up code: allocates, never throws (yaml-cpp's exceptions become
// errors), errors carry the file, the line, the key and the reason.
#include <string>

#include "firmware/cycle/config.hpp"
#include "hal/base/result.hpp"
#include "ivpf/fields.hpp"

namespace firmware::config {

// Parses "x,y,z" or "x,y,z,qw,qx,qy,qz" (metres; unit quaternion within 1e-6). Errors name "--target".
hal::Result<ivpf::Target> parse_target(const std::string& text);

// Applies a YAML document to `c` (unknown keys are errors, naming the file, line and key). Not
// validated here (cycle::validate).
hal::Result<> parse_config(const std::string& yaml_text, const std::string& file, cycle::Config& c);
hal::Result<> load_config(const std::string& path, cycle::Config& out);

}  // namespace firmware::config

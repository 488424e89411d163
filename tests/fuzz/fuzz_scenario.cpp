// The scenario parser (sim::parse_scenario, YAML through yaml-cpp) fed arbitrary text. It must
// either accept the text or return an error naming the file; nothing may escape as an
// exception, crash or run away, and an accepted scenario holds finite numbers.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_input.hpp"
#include "sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::Scenario s;
  if (const hal::Result<> parsed = sim::parse_scenario(text, "fuzz.yaml", s); !parsed) {
    ivpf::fuzz::check(parsed.message().rfind("fuzz.yaml", 0) == 0, "error names the file");
    return 0;
  }
  ivpf::fuzz::check(s.start_q.allFinite(), "finite start configuration");
  ivpf::fuzz::check(std::isfinite(s.duration) && s.duration > 0.0, "positive duration");
  for (const auto& o : s.obstacles) {
    ivpf::fuzz::check(o.position.allFinite() && o.velocity.allFinite(), "finite obstacle motion");
  }
  return 0;
}

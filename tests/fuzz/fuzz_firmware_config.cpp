// The firmware's configuration parser (firmware::config::parse_config, YAML) fed arbitrary text: it
// accepts the text or returns an error naming the file, never throws or crashes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "firmware/config/config_file.hpp"
#include "firmware/cycle/config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  firmware::cycle::Config c;
  if (const hal::Result<> r = firmware::config::parse_config(text, "fuzz.yaml", c); !r) {
    ivpf::fuzz::check(r.error().file == "fuzz.yaml", "error names the file");
    ivpf::fuzz::check(r.message().rfind("fuzz.yaml", 0) == 0, "its message starts with the file");
  }
  return 0;
}

// The firmware's configuration parser (firmware::parse_config, YAML) fed arbitrary text: it
// accepts the text or returns false with an error naming the file, never throws or crashes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "firmware/config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  firmware::Config c;
  std::string error;
  if (!firmware::parse_config(text, "fuzz.yaml", c, error)) {
    ivpf::fuzz::check(error.rfind("fuzz.yaml", 0) == 0, "error names the file");
  }
  return 0;
}

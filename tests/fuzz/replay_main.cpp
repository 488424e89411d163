// Replays inputs through a libFuzzer entry point without libFuzzer: the regression test of every
// fuzz target (the committed corpus and every crash turned regression input), built by GCC in the
// ordinary and ASan builds. Arguments are files or directories (read recursively).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {
bool replay(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "replay: cannot read %s\n", p.c_str());
    return false;
  }
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<std::uint8_t> data(bytes.begin(), bytes.end());
  LLVMFuzzerTestOneInput(data.data(), data.size());
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  int count = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path arg(argv[i]);
    if (std::filesystem::is_directory(arg)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(arg)) {
        if (e.is_regular_file()) {
          if (!replay(e.path())) {
            return 1;
          }
          ++count;
        }
      }
    } else {
      if (!replay(arg)) {
        return 1;
      }
      ++count;
    }
  }
  std::printf("replay: %d inputs, no crash\n", count);
  return count > 0 ? 0 : 1;
}

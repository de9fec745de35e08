// Replays every input kept in fuzz/regressions/ (crashes found by the
// libFuzzer harnesses, plus hand-made edge cases) through the same bodies.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "../../fuzz/fuzz_targets.hpp"

namespace fs = std::filesystem;

namespace {
std::vector<std::uint8_t> bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
int replay(const char* sub, void (*target)(const std::uint8_t*, std::size_t)) {
  int n = 0;
  const fs::path dir = fs::path(DCSERVO_SOURCE_DIR) / "fuzz" / "regressions" / sub;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    const auto data = bytes(e.path());
    SCOPED_TRACE(e.path().string());
    target(data.data(), data.size());  // aborts on a violated property
    ++n;
  }
  return n;
}
}  // namespace

TEST(FuzzRegressions, Loader) { EXPECT_GT(replay("loader", dcservo::fuzz::fuzz_loader), 0); }
TEST(FuzzRegressions, Controller) { EXPECT_GT(replay("controller", dcservo::fuzz::fuzz_controller), 0); }

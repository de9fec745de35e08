// <dcservo/dcservo.hpp> includes every header of the numeric core except the
// Eigen-based Riccati solver, so one include gives the whole core.
#include "dcservo/dcservo.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

TEST(UmbrellaHeader, IncludesEveryCoreHeaderButTheRiccatiSolver) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(DCSERVO_SOURCE_DIR) / "include" / "dcservo";
  std::ifstream in(dir / "dcservo.hpp");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string umbrella = text.str();
  int headers = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".hpp") continue;
    const std::string name = e.path().filename().string();
    if (name == "dcservo.hpp") continue;
    const bool included = umbrella.find("#include \"dcservo/" + name + "\"") != std::string::npos;
    EXPECT_EQ(included, name != "continuous_riccati.hpp") << name;
    ++headers;
  }
  EXPECT_GT(headers, 10);
  dcservo::LoopSettings<float> settings;  // the umbrella compiles and names the core's types
  EXPECT_GT(settings.duration_s, 0.0F);
}

// Tests of `dcservo excite` and `dcservo identify` (src/cli/*_command.cpp):
// excite → identify writes identification.json (docs/model.md §11 keys),
// plant.toml that `dcservo run` accepts; a bad log exits with 2, names the
// row or column and writes nothing.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;

using dcservo::test::read;

class IdentifyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(DCSERVO_BINARY_DIR) / "identify_cli_test" / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  int run(const std::string& args, std::string* err = nullptr) const {
    const auto r = dcservo::test::run_cli(args, dir_);
    if (err) *err = r.err;
    return r.status;
  }
  fs::path dir_;
};

TEST_F(IdentifyCli, ExciteThenIdentifyWritesTheContractFiles) {
  std::ofstream(dir_ / "s.toml") << "name = \"lab\"\n[plant]\nattachment = \"disk\"\ncoulomb_friction_nm = 3e-4\n"
                                    "[sensor]\nmodel = \"encoder\"\n[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n";
  ASSERT_EQ(run("excite \"" + (dir_ / "s.toml").string() + "\" --duration-s 4 --seed 2 --out \"" + (dir_ / "ex").string() + "\""), 0);
  const std::string log = read(dir_ / "ex" / "log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')), "t_s,voltage_v,encoder_counts,current_a");
  std::string err;
  ASSERT_EQ(run("identify \"" + (dir_ / "ex" / "log.csv").string() + "\" --no-plots --out \"" + (dir_ / "id").string() + "\"", &err), 0) << err;
  const auto j = nlohmann::json::parse(read(dir_ / "id" / "identification.json"));
  const auto truth = nlohmann::json::parse(read(dir_ / "ex" / "truth.json"));
  for (const char* key : {"a_per_s", "b_rad_per_s2_per_v", "coulomb_rad_per_s2", "load_rad_per_s2"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    ASSERT_TRUE(j.contains(std::string(key) + "_ci95")) << key;
  }
  EXPECT_NEAR(j["a_per_s"].get<double>(), truth["a_per_s"].get<double>(), 0.01 * truth["a_per_s"].get<double>());
  EXPECT_GE(j["fit_percent"].get<double>(), 98.0);
  EXPECT_EQ(j["samples"].get<int>(), 4000);
  EXPECT_TRUE(j["warnings"].is_array());
  // plant.toml is a [plant] table a scenario can use as it is.
  std::ofstream(dir_ / "check.toml") << "name = \"identified\"\nduration_s = 0.5\n" << read(dir_ / "id" / "plant.toml")
                                     << "[reference]\ntype = \"sine\"\n[[controller]]\ntype = \"pid\"\n";
  EXPECT_EQ(run("run \"" + (dir_ / "check.toml").string() + "\" --quiet --out \"" + (dir_ / "run").string() + "\"", &err), 0) << err;
}

TEST_F(IdentifyCli, BadLogExitsWithTwoNamesTheRowAndWritesNothing) {
  std::ofstream bad(dir_ / "bad.csv");
  bad << "t_s,voltage_v,encoder_counts\n";
  for (int k = 0; k < 150; ++k) bad << k * 0.001 << ',' << (k == 42 ? "x" : "1.0") << ',' << k << '\n';
  bad.close();
  std::string err;
  EXPECT_EQ(run("identify \"" + (dir_ / "bad.csv").string() + "\" --no-plots --out \"" + (dir_ / "id").string() + "\"", &err), 2);
  EXPECT_NE(err.find("row 44"), std::string::npos) << err;
  EXPECT_NE(err.find("voltage_v"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "id"));
}


TEST_F(IdentifyCli, ALogThatDeterminesNoMotorExitsWithTwoAndWritesNoPlant) {
  // Angles near 1e300 rad, and a motor that never moves: neither gives a finite, positive inertia.
  for (const char* kind : {"huge", "still"}) {
    std::ofstream f(dir_ / (std::string(kind) + ".csv"));
    f << "t_s,voltage_v,angle_rad\n";
    for (int k = 0; k < 400; ++k)
      f << k * 0.001 << ',' << (k / 25 % 2 == 0 ? 1.0 : -1.0) << ',' << (kind[0] == 'h' ? 1e300 * (k % 7) : 0.25) << '\n';
    f.close();
    std::string err;
    EXPECT_EQ(run("identify \"" + (dir_ / (std::string(kind) + ".csv")).string() + "\" --no-plots --out \"" +
                  (dir_ / kind).string() + "\"", &err), 2) << kind << ": " << err;
    EXPECT_NE(err.find(std::string(kind) + ".csv"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir_ / kind / "plant.toml")) << kind;
  }
}
}  // namespace

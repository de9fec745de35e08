// Tests of the dcservo command-line tool (src/cli/main.cpp): `dcservo run`
// writes summary.json and one CSV per controller as docs/model.md §10 says; bad
// input exits with 2, names file:line and key on stderr and writes nothing;
// --help works for every subcommand.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "dcservo/sample_record.hpp"

#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;

using Result = dcservo::test::CliResult;
using dcservo::test::read;

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = dcservo::test::fresh_test_folder("cli_test");
  }
  Result run(const std::string& args) const { return dcservo::test::run_cli(args, dir_); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

const char* kScenario = R"(name = "cli pid and lqr"
duration_s = 1.0
[plant]
attachment = "disk"
[reference]
type = "sine"
[[controller]]
type = "pid"
name = "my pid"
[[controller]]
type = "lqr"
)";

TEST_F(CliTest, RunWritesSummaryAndOneCsvPerController) {
  const fs::path scenario = write("s.toml", kScenario);
  const fs::path out = dir_ / "out";
  const Result r = run("run \"" + scenario.string() + "\" --out \"" + out.string() + "\"");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("rms_error_deg"), std::string::npos) << "a table of the figures on stdout:\n" << r.out;
  EXPECT_NE(r.out.find("my pid"), std::string::npos);

  const nlohmann::json j = nlohmann::json::parse(read(out / "summary.json"));
  ASSERT_TRUE(j.contains("scenario"));
  EXPECT_EQ(j["scenario"]["name"], "cli pid and lqr");
  ASSERT_TRUE(j["controllers"].is_array());
  ASSERT_EQ(j["controllers"].size(), 2u);
  std::set<std::string> types;
  for (const auto& c : j["controllers"]) {
    types.insert(c["type"].get<std::string>());
    ASSERT_TRUE(c["name"].is_string());
    for (const char* key : {"rms_error_deg", "max_abs_error_deg", "energy_paper_j", "energy_electrical_j",
                            "mean_abs_voltage_v", "chattering_v", "saturation_fraction"}) {
      ASSERT_TRUE(c.contains(key)) << key;
      ASSERT_TRUE(c[key].is_number()) << key;
      EXPECT_TRUE(std::isfinite(c[key].get<double>())) << key;
    }
    EXPECT_GT(c["rms_error_deg"].get<double>(), 0.0);
    EXPECT_LE(c["rms_error_deg"].get<double>(), c["max_abs_error_deg"].get<double>());
    EXPECT_GE(c["saturation_fraction"].get<double>(), 0.0);
    EXPECT_LE(c["saturation_fraction"].get<double>(), 1.0);
  }
  EXPECT_EQ(types, (std::set<std::string>{"pid", "lqr"}));
  EXPECT_EQ(j["controllers"][0]["name"], "my pid");

  // One CSV per controller, named after it, with the kSignalNames header (without
  // voltage_terminal_v: no driver, no gear) and one row per sample.
  std::string header;
  std::vector<std::string_view> columns;
  for (std::size_t n = 0; n < dcservo::kSignalNames.size(); ++n)
    if (n != dcservo::kTerminalVoltageColumn) columns.push_back(dcservo::kSignalNames[n]);
  for (std::size_t n = 0; n < columns.size(); ++n) header += (n ? "," : "") + std::string(columns[n]);
  int csv_count = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() != ".csv") continue;
    ++csv_count;
    std::ifstream in(e.path());
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, header) << e.path();
    int rows = 0;
    std::string last;
    while (std::getline(in, line)) {
      ++rows;
      last = line;
    }
    EXPECT_EQ(rows, 1000) << e.path();
    // The last row's cumulative electrical energy equals the summary figure.
    std::vector<std::string> fields;
    std::stringstream ss(last);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    ASSERT_EQ(fields.size(), columns.size());
    std::size_t col = 0;
    while (columns[col] != "energy_electrical_j") ++col;
    const std::string stem = e.path().stem().string();
    for (const auto& c : j["controllers"]) {
      const std::string name = c["name"].get<std::string>();
      std::string slug;
      for (char ch : name) slug += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.' ? ch : '_';
      if (slug == stem) {
        EXPECT_NEAR(std::stod(fields[col]), c["energy_electrical_j"].get<double>(), 1e-9 * (1 + std::abs(c["energy_electrical_j"].get<double>())));
      }
    }
  }
  EXPECT_EQ(csv_count, 2);
  EXPECT_TRUE(fs::exists(out / "my_pid.csv"));
  EXPECT_TRUE(fs::exists(out / "lqr.csv"));
  // No staging folder is left behind.
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".out.partial"), std::string::npos) << e.path();
}

// Several files in one process: DIR/<stem>/ holds what `dcservo run FILE`
// alone writes for each (the same summary.json but for the command line, the
// same CSVs); one bad file, or two files whose folders would be the same
// (case ignored), writes nothing; a diverged run is reported with its file
// and the other results are written.
TEST_F(CliTest, SeveralFilesGiveEachOneTheResultsOfItsOwnRun) {
  const fs::path a = write("a.toml", kScenario);
  std::string other = kScenario;
  other.replace(other.find("type = \"sine\""), 13, "type = \"ramp\"");
  const fs::path b = write("b.toml", other);
  const auto quoted = [](const fs::path& p) { return "\"" + p.string() + "\""; };
  // summary.json without the command line.
  const auto figures = [](const fs::path& folder) {
    nlohmann::json j = nlohmann::json::parse(read(folder / "summary.json"));
    EXPECT_EQ(j["provenance"].erase("command_line"), 1U);
    return j.dump();
  };
  const Result both = run("run " + quoted(a) + " " + quoted(b) + " --quiet --out " + quoted(dir_ / "both"));
  ASSERT_EQ(both.status, 0) << both.err;
  for (const fs::path& f : {a, b}) {
    const fs::path alone = dir_ / ("alone-" + f.stem().string());
    const Result r = run("run " + quoted(f) + " --quiet --out " + quoted(alone));
    ASSERT_EQ(r.status, 0) << r.err;
    const fs::path in_batch = dir_ / "both" / f.stem();
    for (const char* file : {"my_pid.csv", "lqr.csv"}) EXPECT_EQ(read(in_batch / file), read(alone / file)) << f << file;
    EXPECT_EQ(figures(in_batch), figures(alone)) << f;
  }
  EXPECT_NE(figures(dir_ / "both" / "a"), figures(dir_ / "both" / "b"));

  // --series none: summary.json only, the same figures.
  const Result none = run("run " + quoted(a) + " " + quoted(b) + " --series none --quiet --out " + quoted(dir_ / "none"));
  ASSERT_EQ(none.status, 0) << none.err;
  EXPECT_EQ(figures(dir_ / "none" / "b"), figures(dir_ / "both" / "b"));
  EXPECT_FALSE(fs::exists(dir_ / "none" / "b" / "lqr.csv"));

  // Refused before any work: a file that does not load (named with its line
  // and key), or two files whose result folders are the same, case ignored.
  fs::create_directories(dir_ / "sub");
  const fs::path same_stem = dir_ / "sub" / "a.toml";
  const fs::path same_folded = dir_ / "sub" / "A.toml";
  fs::copy_file(a, same_stem);
  fs::copy_file(a, same_folded);
  const fs::path bad = write("bad.toml", std::string(kScenario) + "kp = -1\n");
  const int bad_line = int(std::count(kScenario, kScenario + std::strlen(kScenario), '\n')) + 1;
  for (const auto& [args, needle] :
       {std::pair{quoted(a) + " " + quoted(same_stem), std::string("to the folder 'a' as ")},
        std::pair{quoted(a) + " " + quoted(same_folded), std::string("to the folder 'A' as ")},
        std::pair{quoted(a) + " " + quoted(bad),
                  bad.string() + ":" + std::to_string(bad_line) + ":1: key 'controller.kp'"}}) {
    const fs::path out = dir_ / "refused";
    const Result r = run("run " + args + " --quiet --out " + quoted(out));
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }

  // A diverged run: status 3, named with its file; every folder is written.
  std::string wild_text = kScenario;
  wild_text.replace(wild_text.find("name = \"my pid\""), 15, "name = \"my pid\"\nkp = 1e300");
  wild_text.replace(wild_text.find("attachment = \"disk\""), 19, "attachment = \"disk\"\nvoltage_limit_v = 1e308");
  const fs::path wild = write("wild.toml", wild_text);
  const Result diverged = run("run " + quoted(a) + " " + quoted(wild) + " --series none --out " + quoted(dir_ / "wild"));
  EXPECT_EQ(diverged.status, 3) << diverged.err;
  EXPECT_NE(diverged.err.find(" in " + wild.string()), std::string::npos) << diverged.err;
  EXPECT_EQ(figures(dir_ / "wild" / "a"), figures(dir_ / "none" / "a"));
  EXPECT_TRUE(fs::exists(dir_ / "wild" / "wild" / "summary.json"));
}

// Bad input: status 2, one message on stderr naming file:line and key, nothing in DIR.
TEST_F(CliTest, BadInputExitsWithTwoAndWritesNothing) {
  struct Case {
    std::string toml, key;
    int line;
  };
  const Case cases[] = {
      {"duration_s = 1.0\n[plant]\ninductance_h = 0.0\n[[controller]]\ntype = \"pid\"\n", "plant.inductance_h", 3},
      {"duration_s = 1.0\nspeed = 3\n[[controller]]\ntype = \"pid\"\n", "speed", 2},
      {"duration_s = nan\n[[controller]]\ntype = \"pid\"\n", "duration_s", 1},
      {"substeps = 1\nintegrator = \"rk4\"\n[[controller]]\ntype = \"lqr\"\n", "substeps", 1},
      {"[[controller]]\ntype = \"pid\"\nrho = 3.0\n", "controller.rho", 3},
  };
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "previous results";
  for (const Case& c : cases) {
    const fs::path scenario = write("bad.toml", c.toml);
    const Result r = run("run \"" + scenario.string() + "\" --out \"" + out.string() + "\"");
    EXPECT_EQ(r.status, 2) << c.toml;
    EXPECT_NE(r.err.find(scenario.string() + ":" + std::to_string(c.line) + ":"), std::string::npos)
        << "stderr: " << r.err;
    EXPECT_NE(r.err.find("key '" + c.key + "'"), std::string::npos) << "stderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // DIR is untouched: only the file that was there before.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "keep.txt");
  }
  EXPECT_EQ(entries, 1);
  EXPECT_EQ(read(out / "keep.txt"), "previous results");
  // And a DIR that did not exist is not created.
  const fs::path fresh = dir_ / "fresh";
  const Result r = run("run \"" + write("bad.toml", cases[0].toml).string() + "\" --out \"" + fresh.string() + "\"");
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(fresh));
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

TEST_F(CliTest, MissingFileAndBadUsage) {
  Result r = run("run \"" + (dir_ / "nope.toml").string() + "\" --out \"" + (dir_ / "o").string() + "\"");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nope.toml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  r = run("run");  // FILE is required
  EXPECT_EQ(r.status, 2);
  r = run("no-such-subcommand");
  EXPECT_EQ(r.status, 2);
  r = run("");
  EXPECT_EQ(r.status, 2);
}

TEST_F(CliTest, HelpForEverySubcommand) {
  const Result top = run("--help");
  EXPECT_EQ(top.status, 0) << top.err;
  for (const char* sub : {"run", "paper", "keys"}) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << "top-level help lists " << sub;
    const Result r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub << ": " << r.err;
    EXPECT_NE(r.out.find("--help"), std::string::npos) << sub << ":\n" << r.out;
  }
  EXPECT_NE(run("run --help").out.find("--out"), std::string::npos);
  const Result version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_FALSE(version.out.empty());
}

TEST_F(CliTest, KeysPrintsTheSchemaReference) {
  const Result r = run("keys");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, read(fs::path(DCSERVO_SOURCE_DIR) / "docs" / "scenario-keys.md"))
      << "regenerate with: build/dcservo keys > docs/scenario-keys.md";
}

}  // namespace

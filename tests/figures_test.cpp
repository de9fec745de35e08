// Tests of the figure list of include/dcservo/figures.hpp: every figure reads
// its own member of Figures and no other figure reads it (set member i to a
// unique value: key i of figures_json and cell i of a runs.csv row read
// exactly that value, no other key or cell does), the list names every
// figure member once, estimates are null/empty without an estimator, rt's
// measured summary leaves out exactly the figures that need the simulated
// truth, and docs/scenario.md's figure table is the list.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "dcservo/figures.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/sweep/sweep.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo {
namespace {

/// `text` as a Markdown table cell ('|' escaped).
std::string markdown_cell(std::string_view text) {
  std::string out;
  for (char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

template <typename Fn>
void each_figure(Fn&& fn) {
  std::size_t n = 0;
  for_each_figure([&](const auto& c) { fn(c, n++); });
}

/// The figure cells of a runs.csv row (after the leading ',').
std::vector<std::string> cells(const Figures& f) {
  std::string row;
  io::append_figure_cells(row, f);
  std::vector<std::string> out;
  std::istringstream s(row.substr(1));
  for (std::string cell; std::getline(s, cell, ',');) out.push_back(cell);
  if (!row.empty() && row.back() == ',') out.emplace_back();
  return out;
}

TEST(Figures, EveryFigureReadsExactlyItsMember) {
  const auto names = io::sweep_figure_names();
  ASSERT_EQ(names.size(), kFigureCount);
  each_figure([&](const auto& c, std::size_t i) {
    using M = std::decay_t<decltype(Figures{}.*c.member)>;
    Figures f{};
    f.has_estimates = true;
    const M want = M(1000 + 7 * i);
    f.*c.member = want;
    const nlohmann::json j = io::figures_json(f);
    const std::vector<std::string> row = cells(f);
    ASSERT_EQ(j.size(), kFigureCount);
    ASSERT_EQ(row.size(), kFigureCount);
    EXPECT_EQ(names[i], c.name);
    for (std::size_t k = 0; k < kFigureCount; ++k) {
      const std::string key(names[k]);
      if (k == i) {
        EXPECT_EQ(j.at(key).get<double>(), double(want)) << key;
        EXPECT_EQ(row[k], std::to_string(1000 + 7 * i)) << key << " in runs.csv";
      } else {
        EXPECT_NE(j.at(key).get<double>(), double(want)) << key << " reads the member of " << c.name;
        EXPECT_NE(row[k], std::to_string(1000 + 7 * i)) << key << " reads the member of " << c.name << " in runs.csv";
      }
    }
  });
}

TEST(Figures, ListNamesEveryFigureMemberOnce) {
  int same = 0;
  std::set<std::string_view> names;
  each_figure([&](const auto& a, std::size_t i) {
    names.insert(a.name);
    each_figure([&](const auto& b, std::size_t k) {
      if constexpr (std::is_same_v<decltype(a.member), decltype(b.member)>)
        if (k != i && a.member == b.member) {
          ++same;
          ADD_FAILURE() << a.name << " and " << b.name << " read the same member";
        }
    });
  });
  EXPECT_EQ(same, 0);
  EXPECT_EQ(names.size(), kFigureCount);
  EXPECT_EQ(kFigureCount + 1, detail::aggregate_member_count<Figures>());  // + has_estimates
}

TEST(Figures, EstimatesAreUndefinedWithoutAnEstimator) {
  Figures f{};
  f.final_a_hat_per_s = 3.0;
  const nlohmann::json j = io::figures_json(f);
  const std::vector<std::string> row = cells(f);
  each_figure([&](const auto& c, std::size_t i) {
    EXPECT_EQ(j.at(std::string(c.name)).is_null(), c.needs_estimator()) << c.name;
    EXPECT_EQ(row[i].empty(), c.needs_estimator()) << c.name;
  });
}

// What a measured run (dcservo rt) cannot give: the simulated current and the true A, B.
TEST(Figures, TheSimulatedTruthIsNeededByTheElectricalEnergyAndTheEstimateErrors) {
  std::set<std::string_view> truth;
  each_figure([&](const auto& c, std::size_t) {
    if (c.needs_truth()) truth.insert(c.name);
  });
  const std::set<std::string_view> want = {"energy_electrical_j", "final_a_error_pct",    "final_b_error_pct",
                                           "mean_a_error_pct",    "mean_b_error_pct",     "estimate_error_a_pct",
                                           "estimate_error_b_pct"};
  EXPECT_EQ(truth, want);
}

// docs/scenario.md's summary.json table has one row per figure: key, meaning and unit from the list.
TEST(Figures, ScenarioDocTableIsTheList) {
  const std::string path = std::string(DCSERVO_SOURCE_DIR) + "/docs/scenario.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  std::ostringstream text;
  text << in.rdbuf();
  for_each_figure([&](const auto& c) {
    const std::string row =
        "| `" + std::string(c.name) + "` | " + markdown_cell(c.meaning) + " | " + std::string(c.unit) + " |\n";
    EXPECT_NE(text.str().find(row), std::string::npos) << "docs/scenario.md has no row\n" << row;
  });
}

}  // namespace
}  // namespace dcservo

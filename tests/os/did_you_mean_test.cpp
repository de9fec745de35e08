// did_you_mean: the distance is a metric with known values; suggestions only when close.
#include "dcservo/os/did_you_mean.hpp"

#include <array>
#include <string_view>

#include <gtest/gtest.h>

using namespace dcservo::io;

TEST(EditDistance, KnownValuesAndSymmetry) {
  EXPECT_EQ(edit_distance("", ""), 0U);
  EXPECT_EQ(edit_distance("run", "run"), 0U);
  EXPECT_EQ(edit_distance("rnu", "run"), 1U);  // one swap of neighbours
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3U);
  EXPECT_EQ(edit_distance("", "paper"), 5U);
  EXPECT_EQ(edit_distance("RUN", "run"), 0U);
  for (auto [a, b] : {std::pair<std::string_view, std::string_view>{"duration_s", "duraton_s"}, {"lqr", "pid"},
                      {"abc", "cab"}})
    EXPECT_EQ(edit_distance(a, b), edit_distance(b, a));
}

TEST(DidYouMean, SuggestsOnlyCloseCandidates) {
  constexpr std::array<std::string_view, 3> commands{"run", "paper", "keys"};
  EXPECT_EQ(did_you_mean("rnu", commands), " (did you mean 'run'?)");
  EXPECT_EQ(did_you_mean("papr", commands), " (did you mean 'paper'?)");
  EXPECT_EQ(did_you_mean("key", commands), " (did you mean 'keys'?)");
  EXPECT_EQ(did_you_mean("simulate", commands), "");
  EXPECT_EQ(did_you_mean("xyz", commands), "");
  // Equally close: the candidate the word begins wins, wherever it is listed.
  constexpr std::array<std::string_view, 3> subcommands{"run", "tune", "paper"};
  EXPECT_EQ(did_you_mean("tun", subcommands), " (did you mean 'tune'?)");
  EXPECT_EQ(did_you_mean("TUN", subcommands), " (did you mean 'tune'?)");
  EXPECT_EQ(did_you_mean("rn", subcommands), " (did you mean 'run'?)");
  constexpr std::array<std::string_view, 3> keys{"duration_s", "sample_time_s", "name"};
  EXPECT_EQ(closest_match("duraton_s", keys), "duration_s");
  EXPECT_EQ(closest_match("sampletime", keys), "sample_time_s");  // three edits, limit 10 / 3 = 3
  EXPECT_EQ(closest_match("sample", keys), "");                  // seven edits, limit 2
}

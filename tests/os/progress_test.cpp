// ProgressLine: silent when disabled, one redrawn line when enabled, erased at the end.
#include "dcservo/os/progress.hpp"

#include <cstdlib>
#include <sstream>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

using dcservo::io::ProgressLine;

TEST(ProgressLine, RenderShowsFractionAndStep) {
  EXPECT_EQ(ProgressLine::render("paper", 0, 4, "", 8), "paper [........] 0/4");
  EXPECT_EQ(ProgressLine::render("paper", 2, 4, "case-1-2", 8), "paper [####....] 2/4  case-1-2");
  EXPECT_EQ(ProgressLine::render("paper", 9, 4, "", 8), "paper [########] 4/4");  // never beyond the total
  EXPECT_EQ(ProgressLine::render("x", 0, 0, "", 4), "x [####] 0/0");
}

TEST(ProgressLine, DisabledWritesNothing) {
  std::ostringstream out;
  {
    ProgressLine bar("run", 3, false, out);
    bar.advance("a");
    bar.status("b");
    bar.finish();
  }
  EXPECT_TRUE(out.str().empty());
}

TEST(ProgressLine, EnabledDrawsInPlaceAndErasesAtTheEnd) {
  std::ostringstream out;
  {
    ProgressLine bar("run", 2, true, out);
    bar.advance("first");
    bar.advance("second");  // the last step is always drawn
  }
  const std::string s = out.str();
  EXPECT_EQ(s.find('\n'), std::string::npos) << "a progress line never scrolls the terminal";
  EXPECT_NE(s.find("\rrun [############............] 1/2  first\x1b[K"), std::string::npos) << s;
  EXPECT_NE(s.find("2/2  second"), std::string::npos) << s;
  EXPECT_EQ(s.substr(s.size() - 4), "\r\x1b[K") << "the destructor erases the line";
}

TEST(ProgressLine, CountsEveryStepFromManyThreads) {
  std::ostringstream out;
  ProgressLine bar("sweep", 400, true, out);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 100; ++i) bar.advance();
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(bar.done(), 400U);
  bar.finish();
  EXPECT_NE(out.str().find("400/400"), std::string::npos);
}

TEST(ProgressLine, QuietAndCiTurnItOff) {
  EXPECT_FALSE(dcservo::io::progress_wanted(true));
  ::setenv("CI", "true", 1);
  EXPECT_FALSE(dcservo::io::progress_wanted(false));
  ::unsetenv("CI");
}

// The one table formatter: the significant-figure rule (text_table.hpp) and
// the three renderings of the same cells.
#include "dcservo/run/text_table.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace {
using dcservo::io::significant;
using dcservo::io::TextTable;

TEST(Significant, ThreeFiguresFixedInTheMiddleRange) {
  EXPECT_EQ(significant(0.140312), "0.140");
  EXPECT_EQ(significant(1.18934), "1.19");
  EXPECT_EQ(significant(30.2), "30.2");
  EXPECT_EQ(significant(7680.4), "7680");  // integer digits are never dropped
  EXPECT_EQ(significant(-0.00936), "-0.00936");
  EXPECT_EQ(significant(9.996), "10.0");  // rounding carries into the next decade
}

TEST(Significant, ScientificOutsideAndNeverZeroForNonZero) {
  EXPECT_EQ(significant(4.36e-05), "4.36e-5");
  EXPECT_EQ(significant(0.000319), "3.19e-4");
  EXPECT_EQ(significant(2.5e59), "2.50e59");
  EXPECT_EQ(significant(-1.7e308), "-1.70e308");
  EXPECT_EQ(significant(0.0), "0");
  EXPECT_EQ(significant(-0.0), "0");
  // Every non-zero magnitude keeps its digits and parses back to within half a unit of the 3rd figure.
  for (double x = 1e-300; x < 1e300; x *= 7.3) {
    for (double v : {x, -x}) {
      const std::string s = significant(v);
      EXPECT_NE(s.find_first_of("123456789"), std::string::npos) << s;
      EXPECT_EQ(s.find("nan"), std::string::npos);
      const double back = std::strtod(s.c_str(), nullptr);
      EXPECT_NEAR(back / v, 1.0, 5e-3) << v << " -> " << s;
    }
  }
}

TEST(Significant, NonFiniteAreSymbolsNotNan) {
  EXPECT_EQ(significant(std::numeric_limits<double>::quiet_NaN()), "—");
  EXPECT_EQ(significant(-std::numeric_limits<double>::quiet_NaN()), "—");
  EXPECT_EQ(significant(std::numeric_limits<double>::infinity()), "∞");
  EXPECT_EQ(significant(-std::numeric_limits<double>::infinity()), "−∞");
  EXPECT_EQ(dcservo::io::fixed(std::nan(""), 2), "—");
  EXPECT_EQ(dcservo::io::fixed(1e300, 1).size(), 303u);
}

TextTable sample() {
  TextTable t;
  t.header = {"controller", "energy [J]"};
  t.rows = {{"lqr", significant(0.000319)}, {"a|b <x>", significant(30.2)}};
  t.row_class = {"", "fails"};
  return t;
}

TEST(TextTable, PlainAlignsNumbersRight) {
  const std::string p = sample().plain();
  EXPECT_NE(p.find("lqr            3.19e-4\n"), std::string::npos) << p;
  EXPECT_NE(p.find("a|b <x>           30.2\n"), std::string::npos) << p;
}

TEST(TextTable, MarkdownEscapesPipes) {
  const std::string m = sample().markdown();
  EXPECT_NE(m.find("| a\\|b <x> | 30.2 |"), std::string::npos) << m;
  EXPECT_NE(m.find("|---|---:|"), std::string::npos) << m;
}

TEST(TextTable, HtmlEscapesAndCarriesRowClass) {
  const std::string h = sample().html("figures");
  EXPECT_NE(h.find("<table class=\"figures\">"), std::string::npos);
  EXPECT_NE(h.find("<tr class=\"fails\"><td>a|b &lt;x&gt;</td><td>30.2</td></tr>"), std::string::npos) << h;
  EXPECT_NE(h.find("<th>energy [J]</th>"), std::string::npos);
}

}  // namespace

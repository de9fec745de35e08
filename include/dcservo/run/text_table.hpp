// dcservo/run/text_table.hpp — the one table formatter of the edge: the same
// cells rendered as aligned plain text (terminal), GitHub Markdown (tables.md)
// or an HTML <table> (report.html, notebooks), and the one number rule every
// table uses.
//
// Number rule (significant()): `digits` significant figures (default 3); fixed
// notation for 1e-3 ≤ |x| < 1e5 (integer digits are never dropped: 7680, not
// 7.68e3), scientific outside it (1.23e-5, 2.5e59); exactly 0 is "0"; a
// non-zero value never prints as 0.000; NaN is "—" (no data), ±∞ is "∞"/"−∞".
#pragma once

#include <string>
#include <vector>

namespace dcservo::io {

struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Optional CSS class per row (HTML only; empty: none), e.g. a claim's verdict.
  std::vector<std::string> row_class;
  /// Optional alignment per column for plain(): 'l' or 'r' (missing: the first
  /// column left, the others right, for numbers).
  std::string align;
  /// Optional caption: a Markdown/plain line above the table, `<caption>` in HTML.
  std::string caption;

  [[nodiscard]] std::string plain() const;     // columns aligned with spaces, numbers right-aligned
  [[nodiscard]] std::string markdown() const;  // GitHub-flavoured pipe table ('|' in cells escaped)
  [[nodiscard]] std::string html(const std::string& css_class = {}) const;  // <table> with escaped cells
};

/// `value` with `digits` significant figures by the rule above.
[[nodiscard]] std::string significant(double value, int digits = 3);

/// `value` as `printf("%.*g", digits, value)` (shortest text, no trailing zeros: 12, 0.001,
/// 1.5e-07), for numbers quoted in messages rather than table cells.
[[nodiscard]] std::string general(double value, int digits = 6);

/// Fixed-point text with `decimals` digits (for quantities with a natural resolution, e.g. "2°").
[[nodiscard]] std::string fixed(double value, int decimals);

/// Text with &, <, >, " escaped for HTML.
[[nodiscard]] std::string html_escape(const std::string& text);

}  // namespace dcservo::io

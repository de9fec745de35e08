// dcservo/io/text_table.hpp — aligned plain-text and Markdown tables for the CLI.
#pragma once

#include <string>
#include <vector>

namespace dcservo::io {

struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  [[nodiscard]] std::string plain() const;     // columns aligned with spaces
  [[nodiscard]] std::string markdown() const;  // GitHub-flavoured pipe table
};

/// Fixed-point text with `decimals` digits (0–20); "nan", "inf", "-inf"; |value| ≥ 1e15 in %.6e.
[[nodiscard]] std::string fixed(double value, int decimals);

}  // namespace dcservo::io

#include "dcservo/io/text_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dcservo::io {

namespace {
std::size_t display_width(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;  // count UTF-8 code points
  return n;
}
}  // namespace

std::string TextTable::plain() const {
  std::vector<std::size_t> width(header.size(), 0);
  for (std::size_t j = 0; j < header.size(); ++j) width[j] = display_width(header[j]);
  for (const auto& r : rows)
    for (std::size_t j = 0; j < r.size() && j < width.size(); ++j) width[j] = std::max(width[j], display_width(r[j]));
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t j = 0; j < width.size(); ++j) {
      const std::string cell = j < cells.size() ? cells[j] : "";
      const std::string pad(width[j] - display_width(cell), ' ');
      s += (j ? "  " : "") + (j ? pad + cell : cell + pad);
    }
    return s + "\n";
  };
  std::string out = line(header);
  std::size_t total = 0;
  for (auto w : width) total += w + 2;
  out += std::string(total > 2 ? total - 2 : 0, '-') + "\n";
  for (const auto& r : rows) out += line(r);
  return out;
}

std::string TextTable::markdown() const {
  auto line = [](const std::vector<std::string>& cells) {
    std::string s = "|";
    for (const auto& c : cells) s += " " + c + " |";
    return s + "\n";
  };
  std::string out = line(header) + "|";
  for (std::size_t j = 0; j < header.size(); ++j) out += j ? "---:|" : "---|";
  out += "\n";
  for (const auto& r : rows) out += line(r);
  return out;
}

std::string fixed(double value, int decimals) {
  if (std::isnan(value)) return "nan";  // never "-nan"
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  if (std::abs(value) >= 1e15) {
    std::snprintf(buf, sizeof buf, "%.6e", value);  // a fixed-point text would not fit
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.*f", decimals < 0 ? 0 : decimals > 20 ? 20 : decimals, value);
  return buf;
}

}  // namespace dcservo::io

#include "dcservo/run/text_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace dcservo::io {

namespace {
std::size_t display_width(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;  // count UTF-8 code points
  return n;
}

/// "1.23e-05" → "1.23e-5", "2.50e+59" → "2.50e59".
std::string compact_exponent(const std::string& s) {
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mant = s.substr(0, e), exp = s.substr(e + 1);
  bool negative = false;
  if (!exp.empty() && (exp[0] == '+' || exp[0] == '-')) {
    negative = exp[0] == '-';
    exp.erase(0, 1);
  }
  while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
  return mant + "e" + (negative ? "-" : "") + exp;
}
}  // namespace

std::string significant(double value, int digits) {
  if (std::isnan(value)) return "—";
  if (std::isinf(value)) return value > 0 ? "∞" : "−∞";
  if (value == 0.0) return "0";
  digits = std::clamp(digits, 1, 17);
  char buf[64];
  const double mag = std::fabs(value);
  // The exponent after rounding to `digits` figures (9.996 → 10.0 has exponent 1).
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, mag);
  const int exponent = std::atoi(std::string(buf).substr(std::string(buf).find('e') + 1).c_str());
  if (exponent < -3 || exponent >= 5) {
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, value);
    return compact_exponent(buf);
  }
  const int decimals = std::max(0, digits - 1 - exponent);
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

std::string general(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(digits, 1, 17), value);
  return buf;
}

std::string fixed(double value, int decimals) {
  if (std::isnan(value)) return "—";
  if (std::isinf(value)) return value > 0 ? "∞" : "−∞";
  char buf[400];  // %f of 1.8e308 has 309 integer digits
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 17), value);
  return buf;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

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
      const bool left = j < align.size() ? align[j] == 'l' : j == 0;
      s += (j ? "  " : "") + (left ? cell + pad : pad + cell);
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s + "\n";
  };
  std::string out = caption.empty() ? "" : caption + "\n";
  out += line(header);
  std::size_t total = 0;
  for (auto w : width) total += w + 2;
  out += std::string(total > 2 ? total - 2 : 0, '-') + "\n";
  for (const auto& r : rows) out += line(r);
  return out;
}

std::string TextTable::markdown() const {
  auto line = [](const std::vector<std::string>& cells) {
    std::string s = "|";
    for (const auto& c : cells) {
      std::string e;
      for (char ch : c) e += ch == '|' ? std::string("\\|") : std::string(1, ch);
      s += " " + e + " |";
    }
    return s + "\n";
  };
  std::string out = caption.empty() ? "" : caption + "\n\n";
  out += line(header) + "|";
  for (std::size_t j = 0; j < header.size(); ++j) out += j ? "---:|" : "---|";
  out += "\n";
  for (const auto& r : rows) out += line(r);
  return out;
}

std::string TextTable::html(const std::string& css_class) const {
  std::string out = css_class.empty() ? "<table>" : "<table class=\"" + html_escape(css_class) + "\">";
  if (!caption.empty()) out += "<caption>" + html_escape(caption) + "</caption>";
  out += "<thead><tr>";
  for (const auto& h : header) out += "<th>" + html_escape(h) + "</th>";
  out += "</tr></thead><tbody>";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string cls = i < row_class.size() ? row_class[i] : "";
    out += cls.empty() ? "<tr>" : "<tr class=\"" + html_escape(cls) + "\">";
    for (const auto& c : rows[i]) out += "<td>" + html_escape(c) + "</td>";
    out += "</tr>";
  }
  return out + "</tbody></table>\n";
}

}  // namespace dcservo::io

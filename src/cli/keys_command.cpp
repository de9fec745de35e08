// `dcservo keys`: every scenario key with its range and default, as the
// Markdown reference (docs/scenario-keys.md) or, with --no-markdown, as one
// plain aligned table for a terminal; with --options, the commands' options
// (docs/command-options.md, from their field lists: command_options.hpp).
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "dcservo/io/command_options.hpp"
#include "dcservo/io/scenario_schema.hpp"
#include "dcservo/io/text_table.hpp"

namespace dcservo::cli {
namespace {

/// `text` cut at spaces into lines of at most `width` bytes (a longer word stays whole).
std::vector<std::string> wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines{""};
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!lines.back().empty() && lines.back().size() + 1 + word.size() > width) lines.emplace_back();
    lines.back() += (lines.back().empty() ? "" : " ") + word;
    start = end + 1;
  }
  return lines;
}

/// One row per key; a long meaning or range continues on rows below with the
/// other cells empty, so the table stays about 150 columns wide.
std::string schema_plain() {
  io::TextTable t;
  t.header = {"key", "allowed", "default", "applies to", "meaning"};
  t.align = "llrll";
  for (const auto& s : io::scenario_schema()) {
    const std::string key = s.section.empty() ? std::string(s.key) : std::string(s.section) + "." + std::string(s.key);
    const auto allowed = wrap(io::allowed_text(s), 28);
    const auto applies = wrap(s.applies_to.empty() ? std::string("all") : io::bar_list(s.applies_to), 16);
    const auto meaning = wrap(std::string(s.doc), 60);
    const std::size_t n = std::max({allowed.size(), applies.size(), meaning.size()});
    for (std::size_t i = 0; i < n; ++i) {
      auto at = [i](const std::vector<std::string>& v) { return i < v.size() ? v[i] : std::string(); };
      t.rows.push_back({i == 0 ? key : "", at(allowed), i == 0 ? io::default_as_text(s) : "", at(applies), at(meaning)});
    }
  }
  return t.plain();
}

}  // namespace

Command add_keys_command(CLI::App& app) {
  auto markdown = std::make_shared<bool>(true);
  auto options = std::make_shared<bool>(false);
  auto* keys = app.add_subcommand("keys", "Print every scenario key with its range and default");
  keys->add_flag("--options", *options,
                 "Print the options of identify, tune and excite instead (docs/command-options.md, Markdown)");
  keys->add_flag_callback("--markdown", [markdown] { *markdown = true; },
                          "Print the Markdown reference of docs/scenario-keys.md (what runs without flags)");
  keys->add_flag_callback("--no-markdown", [markdown] { *markdown = false; },
                          "Print one plain table for a terminal instead (long cells wrap)");
  return {keys, [markdown, options] {
            if (*options) {
              std::cout << io::options_markdown();
              return 0;
            }
            std::cout << (*markdown ? io::schema_markdown() : schema_plain());
            return 0;
          }};
}

}  // namespace dcservo::cli

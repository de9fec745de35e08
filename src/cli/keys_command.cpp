// `dcservo keys [SECTION]`: every scenario key with its range and default, as
// the Markdown reference (docs/scenario-keys.md) or, with --no-markdown, as
// one plain aligned table for a terminal. SECTION ("controller", "plant",
// "controller.estimator", "top" for the top level) keeps that section and its
// subsections; an unknown one exits 2 with the list of sections.
// With --options, the commands' options instead (docs/command-options.md, from
// their field lists: command_options.hpp).
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "dcservo/options/command_options.hpp"
#include "dcservo/os/did_you_mean.hpp"
#include "dcservo/os/safe_text.hpp"
#include "dcservo/scenario/scenario_schema.hpp"
#include "dcservo/run/text_table.hpp"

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
std::string schema_plain(const std::optional<std::string_view>& only) {
  io::TextTable t;
  t.header = {"key", "allowed", "default", "applies to", "meaning"};
  t.align = "llrll";
  for (const auto& s : io::scenario_schema()) {
    if (only && !io::in_section(s.section, *only)) continue;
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
  auto section = std::make_shared<std::string>();
  auto* keys = app.add_subcommand("keys", "Print every scenario key with its range and default");
  keys->add_option("SECTION", *section, "Only this section and its subsections (controller, plant, ...; top: the top level)");
  auto options = std::make_shared<bool>(false);
  keys->add_flag("--options", *options,
                 "Print the options of the commands instead (docs/command-options.md, Markdown)");
  keys->add_flag_callback("--markdown", [markdown] { *markdown = true; },
                          "Print the Markdown reference of docs/scenario-keys.md (what runs without flags)");
  keys->add_flag_callback("--no-markdown", [markdown] { *markdown = false; },
                          "Print one plain table for a terminal instead (long cells wrap)");
  return {keys, [markdown, section, keys, options] {
            if (*options) {
              std::cout << io::options_markdown();
              return 0;
            }
            std::optional<std::string_view> only;
            if (keys->count("SECTION") > 0) {
              const std::vector<std::string_view> sections = io::schema_sections();
              std::vector<std::string_view> names;
              for (auto s : sections) names.push_back(s.empty() ? std::string_view("top") : s);
              const std::string_view wanted = *section == "top" ? std::string_view() : std::string_view(*section);
              if (std::find(sections.begin(), sections.end(), wanted) == sections.end()) {
                std::cerr << "error: unknown section '" << io::safe_text(*section) << "'"
                          << io::did_you_mean(*section, names) << "; sections:";
                for (auto n : names) std::cerr << " " << n;
                std::cerr << "\n";
                return 2;
              }
              only = wanted;
            }
            std::cout << (*markdown ? io::schema_markdown(only) : schema_plain(only));
            return 0;
          }};
}

}  // namespace dcservo::cli

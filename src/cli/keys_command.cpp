// `dcservo keys`: every scenario key with its range and default, as the
// Markdown reference (docs/scenario-keys.md) or, with --no-markdown, as one
// plain aligned table for a terminal.
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "dcservo/io/scenario_schema.hpp"
#include "dcservo/io/text_table.hpp"

namespace dcservo::cli {
namespace {

std::string schema_plain() {
  io::TextTable t;
  t.header = {"key", "allowed", "default", "applies to", "meaning"};
  for (const auto& s : io::scenario_schema()) {
    const std::string key = s.section.empty() ? std::string(s.key) : std::string(s.section) + "." + std::string(s.key);
    t.rows.push_back({key, io::allowed_text(s), io::default_as_text(s),
                      s.applies_to.empty() ? std::string("all") : io::bar_list(s.applies_to), std::string(s.doc)});
  }
  return t.plain();
}

}  // namespace

Command add_keys_command(CLI::App& app) {
  auto markdown = std::make_shared<bool>(true);
  auto* keys = app.add_subcommand("keys", "Print every scenario key with its range and default");
  keys->add_flag("--markdown,!--no-markdown", *markdown,
                 "Markdown reference as in docs/scenario-keys.md (default), or one plain table");
  return {keys, [markdown] {
            std::cout << (*markdown ? io::schema_markdown() : schema_plain());
            return 0;
          }};
}

}  // namespace dcservo::cli

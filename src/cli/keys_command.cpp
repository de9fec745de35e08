// `dcservo keys`: every scenario key with its range and default.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "dcservo/io/scenario_schema.hpp"

namespace dcservo::cli {

Command add_keys_command(CLI::App& app) {
  auto markdown = std::make_shared<bool>(true);
  auto* keys = app.add_subcommand("keys", "Print every scenario key with its range and default (Markdown)");
  keys->add_flag("--markdown,!--no-markdown", *markdown, "Markdown output");
  return {keys, [] {
            std::cout << io::schema_markdown();
            return 0;
          }};
}

}  // namespace dcservo::cli

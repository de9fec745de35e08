// The first word of the command line must name a subcommand: an unknown one
// is refused before CLI11 parses ("unknown subcommand 'rnu' (did you mean
// 'run'?)"), and a bare `dcservo` lists the subcommands.
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "dcservo/os/did_you_mean.hpp"

namespace dcservo::cli {

int check_subcommand(CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) names.push_back(sub->get_name());
  std::string listed;
  for (const auto& n : names) listed += (listed.empty() ? "" : ", ") + n;
  const std::vector<std::string_view> candidates(names.begin(), names.end());

  for (int i = 1; i < argc; ++i) {
    const std::string_view word = argv[i];
    if (word.starts_with('-')) continue;  // --help, --version: CLI11's
    for (const auto& n : names)
      if (word == n) return 0;
    std::cerr << "error: unknown subcommand '" << word << "'" << io::did_you_mean(word, candidates)
              << "\nthe subcommands are: " << listed << " (dcservo --help)\n";
    return 2;
  }
  bool flag = false;
  for (int i = 1; i < argc; ++i) flag = flag || std::string_view(argv[i]).starts_with('-');
  if (!flag) {
    std::cerr << "error: no subcommand given; the subcommands are: " << listed << " (dcservo --help)\n";
    return 2;
  }
  return 0;
}

}  // namespace dcservo::cli

// dcservo/src/cli/options.hpp — a command's CLI11 options from its options
// struct's field list (dcservo/options/command_options.hpp): `--key-with-dashes`,
// help "meaning [unit] (allowed: …)" with the default, a hidden option per
// renamed one. No CLI11 check: finish() converts enum texts and validates
// every option (io::require_options), so the CLI refuses exactly what Python
// refuses, with the same ConfigError (exit status 2).
#pragma once

#include <list>
#include <map>
#include <span>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "dcservo/options/command_options.hpp"

namespace dcservo::cli {

template <Described S>
class FieldOptions {
 public:
  /// Declares S's options on cmd, bound to s (which outlives the parse); `command` names them in messages.
  void bind(CLI::App* cmd, S& s, std::string_view command, std::span<const io::RenamedOption> renamed = {}) {
    s_ = &s;
    command_ = std::string(command);
    io::for_each_option(s, [&](const auto& f, auto& member) {
      using M = std::decay_t<decltype(member)>;
      const std::string name = io::option_name(f.key, io::Spelling::cli);
      const io::OptionText t{std::string(f.key), std::string(f.unit), io::option_allowed_text(f),
                             io::option_default_text(member), std::string(f.meaning)};
      CLI::Option* opt = nullptr;
      if constexpr (HasEnumTable<M>) {
        opt = cmd->add_option(name, texts_[std::string(f.key)], io::option_help(t));
      } else {
        opt = cmd->add_option(name, member, io::option_help(t));
      }
      opt->default_str(t.default_value);
    });
    for (const auto& r : renamed) {
      old_.emplace_back(r, std::string());
      old_.back().first = r;
      cmd->add_option(io::option_name(r.old_key, io::Spelling::cli), old_.back().second)->group("");
      renamed_.push_back(r);
    }
  }

  /// After parsing: refuses a renamed option, converts enum texts, checks every option. Throws ConfigError.
  void finish() {
    for (const auto& [r, given] : old_)
      if (!given.empty()) io::fail_unknown_option(command_, r.old_key, io::Spelling::cli, {}, renamed_);
    io::for_each_option(*s_, [&](const auto& f, auto& member) {
      using M = std::decay_t<decltype(member)>;
      if constexpr (HasEnumTable<M>) {
        const auto it = texts_.find(std::string(f.key));
        if (it != texts_.end() && !it->second.empty())
          member = io::enum_option<M>(command_, f.key, io::Spelling::cli, it->second);
      }
    });
    io::require_options(*s_, command_, io::Spelling::cli);
  }

 private:
  S* s_ = nullptr;
  std::string command_;
  std::map<std::string, std::string> texts_;             // enum options as given
  std::list<std::pair<io::RenamedOption, std::string>> old_;  // renamed options as given (stable addresses)
  std::vector<io::RenamedOption> renamed_;
};

}  // namespace dcservo::cli

#include "dcservo/options/command_options.hpp"

#include <sstream>
#include <stdexcept>

#include "dcservo/lab/excitation.hpp"
#include "dcservo/lab/identification.hpp"
#include "dcservo/scenario/scenario_schema.hpp"
#include "dcservo/lab/tuning.hpp"
#include "options/rt_option_fields.hpp"

namespace dcservo::io {

std::string option_name(std::string_view key, Spelling spelling) {
  std::string out(key);
  if (spelling == Spelling::cli) {
    for (char& c : out)
      if (c == '_') c = '-';
    out = "--" + out;
  }
  return out;
}

std::string range_text(const Range& r, bool integer) {
  KeySpec s{"", "", integer ? ValueKind::integer : ValueKind::number};
  s.min = r.lo;
  s.max = r.hi;
  s.min_open = r.lo_open;
  s.max_open = r.hi_open;
  return allowed_text(s);
}

namespace {
std::string value_text(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}
}  // namespace

void fail_option(std::string_view command, std::string_view key, Spelling spelling, double value, std::string_view unit,
                 const Range& range, bool integer) {
  std::string problem = "= " + value_text(value);
  if (!unit.empty()) problem += " " + std::string(unit);
  throw ConfigError(std::string(command), 0, 0, option_name(key, spelling),
                    problem + " (allowed: " + range_text(range, integer) + ")");
}

void fail_rule(std::string_view command, std::string_view key, Spelling spelling, double value, std::string_view rule) {
  std::string text(rule);
  if (spelling == Spelling::cli) {  // the rule names options as the CLI spells them
    std::string out;
    std::size_t i = 0;
    while (i < text.size()) {
      const std::size_t j = text.find_first_of(" ,;:()<>=", i);
      const std::string word = text.substr(i, j == std::string::npos ? std::string::npos : j - i);
      out += word.find('_') != std::string::npos ? option_name(word, Spelling::cli) : word;
      if (j == std::string::npos) break;
      out += text[j];
      i = j + 1;
    }
    text = out;
  }
  throw ConfigError(std::string(command), 0, 0, option_name(key, spelling), "= " + value_text(value) + ": " + text);
}

void fail_unknown_option(std::string_view command, std::string_view key, Spelling spelling,
                         std::span<const std::string_view> known, std::span<const RenamedOption> renamed) {
  for (const auto& r : renamed)
    if (r.old_key == key)
      throw ConfigError(std::string(command), 0, 0, option_name(key, spelling),
                        "renamed: the option is now '" + option_name(r.new_key, spelling) + "'");
  std::vector<std::string> names;
  for (auto k : known) names.push_back(option_name(k, spelling));
  std::vector<std::string_view> views(names.begin(), names.end());
  throw ConfigError(std::string(command), 0, 0, option_name(key, spelling),
                    "unknown option" + did_you_mean(option_name(key, spelling), views));
}

void fail_choice(std::string_view command, std::string_view key, Spelling spelling, std::string_view text,
                 std::string_view words) {
  std::vector<std::string_view> choices;
  for_each_word(words, [&](std::string_view w) { choices.push_back(w); });
  throw ConfigError(std::string(command), 0, 0, option_name(key, spelling),
                    "'" + std::string(text) + "' (allowed: one of: " + bar_list(words) + ")" +
                        did_you_mean(text, choices));
}

std::string option_help(const OptionText& o) {
  std::string s = o.meaning;
  if (!o.unit.empty()) s += " [" + o.unit + "]";
  return s + " (allowed: " + o.allowed + ")";
}

std::string options_markdown_table(std::string_view command, std::span<const OptionText> options) {
  std::ostringstream os;
  os << "## `dcservo " << command << "` / `dcservo." << command << "()`\n\n"
     << "| CLI option | Python keyword | unit | allowed | default | meaning |\n"
     << "|---|---|---|---|---|---|\n";
  for (const auto& o : options)
    os << "| `" << option_name(o.key, Spelling::cli) << "` | `" << o.key << "` | " << (o.unit.empty() ? "" : o.unit)
       << " | " << o.allowed << " | " << o.default_value << " | " << o.meaning << " |\n";
  return os.str();
}

const std::vector<CommandOptions>& command_options() {
  static const std::vector<CommandOptions> all = {
      {"identify", option_texts<IdentifyOptions>(), {}},
      {"tune",
       option_texts<TuningOptions>(),
       {{"global_evaluations", "global_evaluations_per_gain"}, {"local_evaluations", "local_evaluations_per_gain"}}},
      {"excite", option_texts<ExcitationOptions>(), {}},
      {"rt", option_texts<rt::RtOptions>(), {}},
      {"virtual-motor", option_texts<rt::VirtualMotorOptions>(), {}},
  };
  return all;
}

const CommandOptions& options_of(std::string_view command) {
  for (const auto& c : command_options())
    if (c.command == command) return c;
  throw std::out_of_range("no options list for command '" + std::string(command) + "'");
}

std::string options_markdown() {
  std::ostringstream os;
  os << "# Command options\n\n"
     << "Generated by `dcservo keys --options > docs/command-options.md` from the field lists of the commands' "
        "options structs (include/dcservo/options/command_options.hpp). The CLI spells an option `--name-with-dashes`, "
        "Python the keyword `name_with_underscores`; both refuse a value outside `allowed` (NaN always, ±inf "
        "unless the range is closed at infinity) with the same message before any work.\n";
  for (const auto& c : command_options()) {
    os << "\n" << options_markdown_table(c.command, c.options);
    if (!c.renamed.empty()) {
      os << "\nRenamed (the old name is refused with the new one):";
      for (const auto& r : c.renamed) os << " `" << r.old_key << "` → `" << r.new_key << "`;";
      os.seekp(-1, std::ios::cur);
      os << ".\n";
    }
  }
  return os.str();
}

}  // namespace dcservo::io

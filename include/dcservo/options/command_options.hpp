// dcservo/options/command_options.hpp — a command's options from its options
// struct's field list (parameter_fields.hpp), the same mechanism as the
// scenario keys.
//
// An options struct S (TuningOptions, ExcitationOptions, IdentifyOptions, …)
// lists its members once in `fields(FieldsOf<S>)`: key (snake_case), member,
// unit, allowed range, meaning; the default is S{}'s member. From that list,
// with no second list anywhere, follow:
//   the CLI's options   `--` + the key with '-' for '_' (src/cli/options.hpp),
//                       with `--help` text "meaning [unit] (allowed: …)",
//   Python's keywords   the key itself (python/bind_options.hpp),
//   validation          require_options(): every option against its range
//                       (NaN is never in a range, ±inf only at a closed
//                       infinite end), then relations(S); a violation throws
//                       ConfigError "COMMAND: key 'NAME': = VALUE [unit] (allowed: RANGE)",
//                       NAME spelt as the caller's interface spells it,
//   the reference       options_markdown() (`dcservo keys --options`, docs/command-options.md).
// An enum option converts through its enum_table; an unknown text is refused
// with the allowed words and the closest one ("did you mean").
// A renamed option is refused with an error that names the new name.
#pragma once

#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/did_you_mean.hpp"
#include "dcservo/parameter_fields.hpp"

namespace dcservo::io {

/// How an interface spells an option: `--holdout-fraction` (CLI) or `holdout_fraction` (Python).
enum class Spelling { cli, python };

[[nodiscard]] std::string option_name(std::string_view key, Spelling spelling);

/// "(0, inf)", "[0.05, 0.6]", "integer in [1, 100000]": a range as the messages and docs write it.
[[nodiscard]] std::string range_text(const Range& r, bool integer);

/// One option as text, for `--help`, the Markdown reference and Python's `_option_fields`.
struct OptionText {
  std::string key, unit, allowed, default_value, meaning;
};

/// An old option name and the name that replaced it.
struct RenamedOption {
  std::string_view old_key, new_key;
};

/// Throws the ConfigError for an option out of range.
[[noreturn]] void fail_option(std::string_view command, std::string_view key, Spelling spelling, double value,
                              std::string_view unit, const Range& range, bool integer);
/// Throws the ConfigError for a rule between options (relations(S)).
[[noreturn]] void fail_rule(std::string_view command, std::string_view key, Spelling spelling, double value,
                            std::string_view rule);
/// Throws the ConfigError for an unknown option name (naming the new name of a
/// renamed one, else the closest known name).
[[noreturn]] void fail_unknown_option(std::string_view command, std::string_view key, Spelling spelling,
                                      std::span<const std::string_view> known, std::span<const RenamedOption> renamed);
/// Throws the ConfigError for a text that is not one of `words` ('|'-separated).
[[noreturn]] void fail_choice(std::string_view command, std::string_view key, Spelling spelling, std::string_view text,
                              std::string_view words);

template <typename M>
inline constexpr bool kIntegerOption = std::is_integral_v<M> && !std::is_same_v<M, bool>;

/// The member types an option can have: a number, a flag or an enum with a table.
template <typename M>
concept OptionValue = std::is_arithmetic_v<M> || HasEnumTable<M>;

/// Calls fn(field, member) for each option of s (a field with a key), nested
/// option structs included, in list order.
template <typename S, typename Fn>
  requires Described<std::remove_const_t<S>>
void for_each_option(S& s, Fn&& fn) {
  for_each_field<std::remove_const_t<S>>([&](const auto& f) {
    using M = typename std::decay_t<decltype(f)>::Member;
    if constexpr (Described<std::remove_const_t<M>>) {
      if (f.count != -2) for_each_option(s.*f.member, fn);  // opaque(): carried, not options
    } else if constexpr (OptionValue<std::remove_const_t<M>>) {
      if (!f.key.empty()) fn(f, s.*f.member);
    }
  });
}

/// The keys of S's options, in list order.
template <Described S>
[[nodiscard]] std::vector<std::string_view> option_keys() {
  std::vector<std::string_view> keys;
  const S s{};
  for_each_option(s, [&](const auto& f, const auto&) { keys.push_back(f.key); });
  return keys;
}

/// The words of an enum's table, '|'-separated.
template <HasEnumTable E>
[[nodiscard]] std::string enum_words() {
  std::string out;
  for (const auto& e : enum_table(EnumTag<E>{})) out += (out.empty() ? "" : "|") + std::string(e.text);
  return out;
}

/// The value of enum option `key` named `text`; else ConfigError with the allowed words.
template <HasEnumTable E>
[[nodiscard]] E enum_option(std::string_view command, std::string_view key, Spelling spelling, std::string_view text) {
  if (const auto e = enum_from_text<E>(text)) return *e;
  fail_choice(command, key, spelling, text, enum_words<E>());
}

/// Checks one value against its field's range (ConfigError when outside).
template <typename F, typename M>
void require_option(std::string_view command, const F& f, const M& value, Spelling spelling) {
  if constexpr (std::is_arithmetic_v<M> && !std::is_same_v<M, bool>) {
    if (!f.range.contains(double(value)))
      fail_option(command, f.key, spelling, double(value), f.unit, f.range, kIntegerOption<M>);
  }
}

/// Every option of s against its range, then relations(s) (the rule as the problem).
template <Described S>
void require_options(const S& s, std::string_view command, Spelling spelling) {
  for_each_option(s, [&](const auto& f, const auto& v) { require_option(command, f, v, spelling); });
  const Violation v = check(s);
  if (v.ok()) return;
  if (!v.rule.empty()) fail_rule(command, v.key, spelling, v.value, v.rule);
  fail_option(command, v.key, spelling, v.value, {}, v.range, false);
}

/// Default of an option as text ("0.3", "150", "prbs").
template <typename M>
[[nodiscard]] std::string option_default_text(const M& value) {
  if constexpr (HasEnumTable<M>) {
    return std::string(enum_text(value));
  } else if constexpr (std::is_same_v<M, bool>) {
    return value ? "true" : "false";
  } else if constexpr (kIntegerOption<M>) {
    return std::to_string(value);
  } else {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", double(value));
    return buf;
  }
}

/// The "allowed" text of an option: its range, or its enum's words.
template <typename F>
[[nodiscard]] std::string option_allowed_text(const F& f) {
  using M = typename F::Member;
  if constexpr (HasEnumTable<M>) {
    std::string out = "one of: ";
    bool first = true;
    for (const auto& e : enum_table(EnumTag<M>{})) {
      out += (first ? "" : ", ") + std::string(e.text);
      first = false;
    }
    return out;
  } else if constexpr (std::is_same_v<M, bool>) {
    return "true or false";
  } else {
    return range_text(f.range, kIntegerOption<M>);
  }
}

/// Every option of S as text, in list order (defaults from S{}).
template <Described S>
[[nodiscard]] std::vector<OptionText> option_texts() {
  std::vector<OptionText> out;
  const S s{};
  for_each_option(s, [&](const auto& f, const auto& v) {
    out.push_back({std::string(f.key), std::string(f.unit), option_allowed_text(f), option_default_text(v),
                   std::string(f.meaning)});
  });
  return out;
}

/// `--help` text of one option: "meaning [unit] (allowed: …)".
[[nodiscard]] std::string option_help(const OptionText& o);

/// One command's options as a Markdown table (name, unit, allowed, default, meaning).
[[nodiscard]] std::string options_markdown_table(std::string_view command, std::span<const OptionText> options);

/// The commands whose options come from field lists, and the reference of all of them.
struct CommandOptions {
  std::string_view command;
  std::vector<OptionText> options;
  std::vector<RenamedOption> renamed;
};
[[nodiscard]] const std::vector<CommandOptions>& command_options();
/// The entry of `command` (a programming error if there is none: throws std::out_of_range).
[[nodiscard]] const CommandOptions& options_of(std::string_view command);
[[nodiscard]] std::string options_markdown();

}  // namespace dcservo::io

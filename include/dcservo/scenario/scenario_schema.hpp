// dcservo/scenario/scenario_schema.hpp — the scenario keys (docs/model.md §10) as a
// flat table: section, name, kind, unit, allowed range or choices, default,
// where it applies, meaning. It is derived, never written: every row comes
// from a parameter struct's field list through the sections of
// scenario_sections.hpp, each default from the struct's member initialiser.
// `dcservo keys` prints it as docs/scenario-keys.md; the loader's messages
// name the allowed values in the same words (allowed_text).
#pragma once

#include <algorithm>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dcservo::io {

enum class ValueKind { number, integer, string, boolean, number_pair };

struct KeySpec {
  std::string_view section;  // "", "plant", "plant.schedule", "sensor", "reference", "reference.add", "controller", "controller.estimator"
  std::string_view key;
  ValueKind kind;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // true: value must be > min (else ≥)
  bool max_open = false;  // true: value must be < max (else ≤)
  std::string_view choices{};       // '|'-separated, for strings
  double default_number = 0.0;      // numbers, integers, booleans (0/1), pair first element
  double default_second = 0.0;      // pair second element
  std::string_view default_text{};  // strings; "" with required=true means no default
  bool required = false;
  std::string_view applies_to{};    // '|'-separated selector words (bare, or key=word); empty: all
  std::string_view doc{};
  std::string_view unit{};
};

[[nodiscard]] std::span<const KeySpec> scenario_schema() noexcept;
/// The first entry for section.key, or nullptr (a key may have one entry per
/// place it applies, e.g. `amplitude_rad` for a sine and for a step).
[[nodiscard]] const KeySpec* find_key(std::string_view section, std::string_view key) noexcept;
/// "(0, inf)", "[0, 1]", "one of: a, b" — the allowed values as text.
[[nodiscard]] std::string allowed_text(const KeySpec& spec);
/// "a|b" as "a, b".
[[nodiscard]] std::string bar_list(std::string_view choices);
/// Calls f(word) for each word of a '|'-separated list ("a|b|c").
template <typename F>
void for_each_word(std::string_view list, F&& f) {
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t end = std::min(list.find('|', start), list.size());
    f(list.substr(start, end - start));
    start = end + 1;
  }
}
/// Whether `word` is one of the words of a '|'-separated list.
[[nodiscard]] inline bool in_bar_list(std::string_view list, std::string_view word) {
  bool found = false;
  for_each_word(list, [&](std::string_view w) { found = found || w == word; });
  return found;
}
/// The value one word of an `applies` list names for that selector: the text
/// after `key=`, or a bare word among the choices; "" when it names another.
[[nodiscard]] inline std::string_view selector_word(std::string_view w, std::string_view key,
                                                    std::string_view choices) {
  const auto eq = w.find('=');
  if (eq != std::string_view::npos) return w.substr(0, eq) == key ? w.substr(eq + 1) : std::string_view{};
  return in_bar_list(choices, w) ? w : std::string_view{};
}
/// The words of an `applies` list that name values of one selector (the enum
/// key `key` of a section, with `choices`): each `key=word` (an explicit
/// selector, e.g. `method=robust` for an estimator method) and each bare word
/// among the choices (e.g. a controller type), as "a|b"; "" when none does, and
/// then the selector does not restrict the key.
[[nodiscard]] inline std::string selector_words(std::string_view applies, std::string_view key,
                                                std::string_view choices) {
  std::string out;
  for_each_word(applies, [&](std::string_view w) {
    const std::string_view value = selector_word(w, key, choices);
    if (!value.empty() && !in_bar_list(out, value)) (out += out.empty() ? "" : "|") += value;
  });
  return out;
}
/// True when `value` is allowed for that selector: no word names the selector,
/// or one names `value` (selector_words without building the list).
[[nodiscard]] inline bool selector_allows(std::string_view applies, std::string_view key, std::string_view choices,
                                          std::string_view value) {
  bool named = false, allowed = false;
  for_each_word(applies, [&](std::string_view w) {
    const std::string_view v = selector_word(w, key, choices);
    named = named || !v.empty();
    allowed = allowed || (!v.empty() && v == value);
  });
  return !named || allowed;
}
[[nodiscard]] std::string default_as_text(const KeySpec& spec);
/// Interns text for the table's string_views (the edge, at start-up).
[[nodiscard]] std::string_view keep_text(std::string text);
/// The schema as a Markdown reference (one table per section).
[[nodiscard]] std::string schema_markdown();
/// Only the tables of section `only` and its subsections ("controller" also
/// gives "controller.estimator"; "" the top level), without the preamble; all
/// of it with std::nullopt.
[[nodiscard]] std::string schema_markdown(std::optional<std::string_view> only);
/// Whether `section` is `wanted` or one of its subsections.
[[nodiscard]] bool in_section(std::string_view section, std::string_view wanted) noexcept;
/// The schema's sections in their order ("" is the top level).
[[nodiscard]] std::vector<std::string_view> schema_sections();

}  // namespace dcservo::io

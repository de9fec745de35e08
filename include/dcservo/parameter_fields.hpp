// dcservo/parameter_fields.hpp — parameter structs that describe themselves.
//
// Each parameter struct S lists its members once, in `fields(FieldsOf<S>)`
// (found by argument-dependent lookup next to S): for every member its key,
// member pointer, unit, allowed range with open or closed ends, one-line
// meaning and where it applies (words of the section's selectors: a bare word
// names a value of the selector whose choices hold it, e.g. a controller type;
// `key=word` names the selector explicitly, e.g. `method=robust`, where a word
// is a value of more than one selector). The default of a key is the member's
// initialiser, read from S{}. A member that is not a key (set by the edge or
// derived) is listed with an empty key, so that it is still converted.
// From that list follow, with no second list anywhere:
//   convert<To>(from)  the one conversion between scalar types (element by element),
//   check(p)           the first member outside its range, then `relations(p)`
//                      (cross-member rules of S); no allocation,
//   the scenario schema, loader, `dcservo keys` and the Python keyword interface (src/, python/).
// Enums convert to and from text through one table each, `enum_table(EnumTag<E>)`.
// `static_assert(lists_every_member<S>())` checks that no member is left out,
// `members_distinct<S>()` that no member is listed twice.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

namespace dcservo {

// ---------------------------------------------------------------- enums from one table

template <typename E>
struct EnumTag {};

template <typename E>
struct EnumText {
  std::string_view text;
  E value;
};

template <typename E>
concept HasEnumTable = std::is_enum_v<E> && requires { enum_table(EnumTag<E>{}); };

/// The value named `text`, or nothing (an unknown text is the caller's error).
template <HasEnumTable E>
[[nodiscard]] constexpr std::optional<E> enum_from_text(std::string_view text) noexcept {
  for (const auto& e : enum_table(EnumTag<E>{}))
    if (e.text == text) return e.value;
  return std::nullopt;
}

/// The text of `value`; empty for a value missing from the table (a programming error).
template <HasEnumTable E>
[[nodiscard]] constexpr std::string_view enum_text(E value) noexcept {
  for (const auto& e : enum_table(EnumTag<E>{}))
    if (e.value == value) return e.text;
  return {};
}

// ---------------------------------------------------------------- ranges

/// Allowed values of a number: [lo, hi] with each end open or closed. An
/// infinite end is allowed only when closed (b_max = inf, say). NaN never is.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;
  [[nodiscard]] constexpr bool contains(double x) const noexcept {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
};

namespace ranges {
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr Range real{-kInf, kInf, true, true};               // finite
inline constexpr Range positive{0.0, kInf, true, true};             // (0, inf)
inline constexpr Range nonnegative{0.0, kInf, false, true};         // [0, inf)
inline constexpr Range positive_or_inf{0.0, kInf, true, false};     // (0, inf]
inline constexpr Range unit_open_closed{0.0, 1.0, true, false};     // (0, 1]
inline constexpr Range unit_open{0.0, 1.0, true, true};             // (0, 1)
constexpr Range closed(double lo, double hi) noexcept { return {lo, hi, false, false}; }
}  // namespace ranges

// ---------------------------------------------------------------- fields

/// One member of S: `key` (empty: not a key), the member, and its description.
/// For an array member, `first`/`count` select the elements the key covers
/// (count 0: the whole array).
template <typename S, typename M>
struct Field {
  using Struct = S;
  using Member = M;
  std::string_view key;
  M S::*member;
  std::string_view unit{};
  Range range = ranges::real;
  std::string_view meaning{};
  std::string_view applies{};  // '|'-separated selector words (bare, or key=word); empty: everywhere
  int first = 0;
  int count = 0;
};

template <typename S, typename M>
constexpr Field<S, M> field(std::string_view key, M S::*member, std::string_view unit, Range range,
                            std::string_view meaning, std::string_view applies = {}) noexcept {
  return {key, member, unit, range, meaning, applies};
}
/// Elements [first, first + count) of an array member as one key.
template <typename S, typename M>
constexpr Field<S, M> slice(std::string_view key, M S::*member, int first, int count, std::string_view unit,
                            Range range, std::string_view meaning, std::string_view applies = {}) noexcept {
  return {key, member, unit, range, meaning, applies, first, count};
}
/// A member that is no key: converted, not read from a scenario.
template <typename S, typename M>
constexpr Field<S, M> internal(M S::*member, std::string_view meaning) noexcept {
  return {{}, member, {}, ranges::real, meaning, {}, 0, -1};
}

/// A member that is no key and whose own fields are not options of S either
/// (a described struct carried along, e.g. a drivetrain inside motor constants).
template <typename S, typename M>
constexpr Field<S, M> opaque(M S::*member, std::string_view meaning) noexcept {
  return {{}, member, {}, ranges::real, meaning, {}, 0, -2};
}

template <typename S>
struct FieldsOf {};

template <typename S>
concept Described = requires { fields(FieldsOf<S>{}); };

template <typename S>
[[nodiscard]] constexpr auto fields_of() noexcept {
  return fields(FieldsOf<S>{});
}

/// Calls fn(field) for each field of S, in order.
template <Described S, typename Fn>
constexpr void for_each_field(Fn&& fn) {
  std::apply([&](const auto&... f) { (fn(f), ...); }, fields_of<S>());
}

template <typename T>
struct IsStdArray : std::false_type {};
template <typename T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

// ---------------------------------------------------------------- conversion

template <typename To, typename From>
constexpr void convert_member(To& to, const From& from) noexcept {
  if constexpr (IsStdArray<To>::value) {
    for (std::size_t n = 0; n < to.size(); ++n) convert_member(to[n], from[n]);
  } else if constexpr (Described<To>) {
    auto to_fields = fields_of<To>();
    auto from_fields = fields_of<From>();
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (convert_member(to.*std::get<I>(to_fields).member, from.*std::get<I>(from_fields).member), ...);
    }(std::make_index_sequence<std::tuple_size_v<decltype(to_fields)>>{});
  } else {
    to = static_cast<To>(from);
  }
}

/// The same parameters in another scalar type (To = S<float> from S<double>, …).
template <Described To, Described From>
[[nodiscard]] constexpr To convert(const From& from) noexcept {
  To to{};
  convert_member(to, from);
  return to;
}

// ---------------------------------------------------------------- checks

/// The first violated condition of a parameter set: key, value, allowed range
/// (or, for a rule between members, the rule as text). `ok()` when none.
struct Violation {
  std::string_view key{};
  double value = 0.0;
  Range range{};
  std::string_view rule{};  // set for a cross-member rule
  int element = -1;         // array element, −1 for a scalar
  [[nodiscard]] constexpr bool ok() const noexcept { return key.empty(); }
};

template <typename T>
constexpr Violation check_value(std::string_view key, const T& v, Range r, int first, int count) noexcept {
  if constexpr (IsStdArray<T>::value) {
    const int end = count > 0 ? first + count : int(v.size());
    for (int n = count > 0 ? first : 0; n < end; ++n)
      if (!r.contains(double(v[std::size_t(n)]))) return {key, double(v[std::size_t(n)]), r, {}, n};
  } else if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    if (!r.contains(double(v))) return {key, double(v), r, {}, -1};
  }
  return {};
}

/// Rules between members of S (overload next to S); none by default.
template <typename S>
constexpr Violation relations(const S&) noexcept {
  return {};
}

/// Every key of p (nested structs included) against its range, then relations(p).
template <Described S>
[[nodiscard]] constexpr Violation check(const S& p) noexcept {
  Violation out{};
  for_each_field<S>([&](const auto& f) {
    if (!out.ok()) return;
    using M = typename std::decay_t<decltype(f)>::Member;
    if constexpr (Described<M>) {
      out = check(p.*f.member);
    } else if (!f.key.empty()) {
      out = check_value(f.key, p.*f.member, f.range, f.first, f.count);
    }
  });
  if (out.ok()) out = relations(p);
  return out;
}

// ---------------------------------------------------------------- every member listed

namespace detail {
struct AnyValue {
  template <typename T>
  constexpr operator T() const noexcept;  // NOLINT: declared only, for unevaluated brace-initialisation
};
template <typename T, std::size_t... I>
constexpr bool brace_initialisable(std::index_sequence<I...>) noexcept {
  return requires { T{(void(I), AnyValue{})...}; };
}
template <typename T, std::size_t N = 0>
constexpr std::size_t aggregate_member_count() noexcept {
  if constexpr (brace_initialisable<T>(std::make_index_sequence<N + 1>{}))
    return aggregate_member_count<T, N + 1>();
  else
    return N;
}
}  // namespace detail

/// True when the field list names every member of the aggregate S once (a
/// slice that does not start at element 0 adds no member).
template <Described S>
[[nodiscard]] constexpr bool lists_every_member() noexcept {
  std::size_t listed = 0;
  for_each_field<S>([&](const auto& f) {
    if (f.first == 0) ++listed;
  });
  return listed == detail::aggregate_member_count<S>();
}

/// True when no two fields of S name the same member (the same element range
/// of an array counts as the same): a copied line whose member pointer was not
/// changed fails here, though lists_every_member's count may still match.
template <Described S>
[[nodiscard]] constexpr bool members_distinct() noexcept {
  bool distinct = true;
  const auto list = fields_of<S>();
  std::apply(
      [&](const auto&... a) {
        auto count_same = [&](const auto& x) {
          int same = 0;
          auto compare = [&](const auto& y) {
            if constexpr (std::is_same_v<decltype(x.member), decltype(y.member)>)
              if (x.member == y.member && x.first == y.first) ++same;
          };
          (compare(a), ...);
          if (same != 1) distinct = false;
        };
        (count_same(a), ...);
      },
      list);
  return distinct;
}

}  // namespace dcservo

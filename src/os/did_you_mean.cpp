#include "dcservo/os/did_you_mean.hpp"

#include <algorithm>
#include <vector>

namespace dcservo::io {

namespace {
char lower(char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; }
}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  // d[i][j]: edits between the first i characters of a and the first j of b.
  std::vector<std::size_t> d((n + 1) * (m + 1));
  const auto at = [&](std::size_t i, std::size_t j) -> std::size_t& { return d[i * (m + 1) + j]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (std::size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
        at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
    }
  return at(n, m);
}

std::string closest_match(std::string_view word, std::span<const std::string_view> candidates) {
  const std::size_t limit = std::max<std::size_t>(1, word.size() / 3);
  const auto starts_with_word = [&](std::string_view c) {
    if (c.size() < word.size()) return false;
    for (std::size_t i = 0; i < word.size(); ++i)
      if (lower(c[i]) != lower(word[i])) return false;
    return true;
  };
  std::string best;
  std::size_t best_distance = limit + 1;
  bool best_is_completion = false;
  for (std::string_view c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    const bool completion = starts_with_word(c);
    if (dist < best_distance || (dist == best_distance && completion && !best_is_completion)) {
      best_distance = dist;
      best_is_completion = completion;
      best = std::string(c);
    }
  }
  return best;
}

std::string did_you_mean(std::string_view word, std::span<const std::string_view> candidates) {
  const std::string best = closest_match(word, candidates);
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

}  // namespace dcservo::io

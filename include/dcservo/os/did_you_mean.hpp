// dcservo/os/did_you_mean.hpp — the suggestion in "unknown subcommand 'rnu'
// (did you mean 'run'?)" and in the loader's unknown-key message.
//
// The distance is the optimal string alignment distance (insertions,
// deletions, substitutions and swaps of neighbours each cost 1; ASCII case is
// ignored). A candidate is suggested when it is the closest and at most
// max(1, |word| / 3) edits away, so short words get one edit and nothing far
// off is offered. Among equally close candidates one that starts with the
// word wins ("tun" → "tune", not "run"), then the first.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace dcservo::io {

/// Edits between a and b (case-insensitive optimal string alignment).
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` within the threshold above, or "" (ties as above).
[[nodiscard]] std::string closest_match(std::string_view word, std::span<const std::string_view> candidates);

/// " (did you mean 'x'?)" for the closest match, or "".
[[nodiscard]] std::string did_you_mean(std::string_view word, std::span<const std::string_view> candidates);

}  // namespace dcservo::io

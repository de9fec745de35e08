// dcservo/os/safe_text.hpp — text that is safe to print on a terminal and to put in JSON.
//
// safe_text(s): valid UTF-8 passes through; each byte of an invalid UTF-8
// sequence, each control character (U+0000–U+001F, U+007F, U+0080–U+009F:
// terminal escape codes) are
// shown as \xNN. Used for names in tables and for paths in messages.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace dcservo::io {

[[nodiscard]] std::string safe_text(std::string_view s);
/// Valid UTF-8 (control characters included) as it is, each byte of an invalid sequence as \\xNN:
/// what a JSON string can hold (argv bytes and file names in summary.json, provenance).
[[nodiscard]] std::string utf8_text(std::string_view s);
/// safe_text of the path's bytes.
[[nodiscard]] std::string display_path(const std::filesystem::path& p);

}  // namespace dcservo::io

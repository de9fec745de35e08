// src/rt/refusal.hpp — a ConfigError (exit status 2, nothing sent or written)
// from one message "WHERE: PROBLEM", WHERE being the option or file at fault.
#pragma once

#include <string>

#include "dcservo/os/config_error.hpp"

namespace dcservo::rt {

[[nodiscard]] inline io::ConfigError refusal(const std::string& message) {
  const auto colon = message.find(": ");
  if (colon == std::string::npos) return io::ConfigError("dcservo", 0, 0, "", message);
  return io::ConfigError(message.substr(0, colon), 0, 0, "", message.substr(colon + 2));
}

}  // namespace dcservo::rt

// dcservo/os/config_error.hpp — the one error type of configuration loading.
//
// Thrown at load time only (never on the step path). what() reads
//   FILE:LINE:COLUMN: key 'SECTION.KEY': PROBLEM (allowed: RANGE)
// with the parts that are known.
#pragma once

#include <stdexcept>
#include <string>

namespace dcservo::io {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, int column, std::string key, std::string problem)
      : std::runtime_error(format(file, line, column, key, problem)),
        file_(std::move(file)), line_(line), column_(column), key_(std::move(key)), problem_(std::move(problem)) {}

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] int column() const noexcept { return column_; }
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& problem() const noexcept { return problem_; }

 private:
  static std::string format(const std::string& file, int line, int column, const std::string& key,
                            const std::string& problem) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
    if (!s.empty()) s += ": ";
    if (!key.empty()) s += "key '" + key + "': ";
    return s + problem;
  }
  std::string file_;
  int line_, column_;
  std::string key_, problem_;
};

}  // namespace dcservo::io

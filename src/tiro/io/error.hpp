// Typed errors for bad input. The library throws them; the CLI prints them and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace tiro::io {

/// Bad or missing input data. what() names the file and, for text files, the 1-based line.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& message, int line = 0)
      : std::runtime_error(format(file, message, line)), file_(file), line_(line) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  static std::string format(const std::string& file, const std::string& message, int line) {
    return line > 0 ? file + " line " + std::to_string(line) + ": " + message
                    : file + ": " + message;
  }
  std::string file_;
  int line_;
};

/// Bad configuration: unknown key, wrong type, value out of range.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tiro::io

// The one error type for bad configuration, job and scene files.
//
// what() reads "FILE:LINE:COLUMN: KEY.PATH: MESSAGE", where MESSAGE names the value seen and what
// is allowed. Line and column are 1-based; 0 when the problem is with the file as a whole.
#pragma once

#include <stdexcept>
#include <string>

namespace parapick::config {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, int column, std::string key, const std::string& message);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_;
};

}  // namespace parapick::config

#pragma once
// Typed errors of the OccamView library. Library code throws; only the CLI prints.

#include <stdexcept>
#include <string>

namespace occamview {

/// Base of every error the library throws. The message names the file, field and value at fault.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A file was read but its content is malformed (bad header, truncated payload, bad field).
class FormatError : public Error {
 public:
  using Error::Error;
};

/// A configuration value or an argument is out of its valid range.
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A named thing (home, room, model, scene) does not exist.
class NotFoundError : public Error {
 public:
  using Error::Error;
};

/// A value as an error message shows it: whole up to `max_chars`, else its first `max_chars`
/// characters and how many there were, so that a mistaken multi-megabyte value does not fill
/// the terminal.
inline std::string shownValue(const std::string& value, std::size_t max_chars = 200) {
  if (value.size() <= max_chars) return value;
  return value.substr(0, max_chars) + "... (" + std::to_string(value.size()) + " characters)";
}

}  // namespace occamview

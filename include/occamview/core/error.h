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

}  // namespace occamview

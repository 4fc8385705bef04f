#pragma once
// Typed errors. Bad user input raises InputError (the CLI prints it and exits 1); a missing row
// raises NotFoundError; programmer errors use assertions, never these.
#include <cctype>
#include <stdexcept>
#include <string>

namespace rovernav {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The user's data or files are wrong: the message names the file and what is wrong with it.
class InputError : public Error {
 public:
  using Error::Error;
};

// A requested row or object does not exist.
class NotFoundError : public Error {
 public:
  using Error::Error;
};

// The store itself failed (SQLite error, newer schema, corruption).
class StoreError : public Error {
 public:
  using Error::Error;
};

// An error as one line: a message that spans lines (OpenCV's what() ends in a newline) is joined,
// trailing white space dropped.
inline std::string OneLine(std::string message) {
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!message.empty() && std::isspace(static_cast<unsigned char>(message.back()))) message.pop_back();
  return message;
}

}  // namespace rovernav

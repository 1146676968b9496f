// Errors with a meaning for the command line (docs/design.md "Exit codes").
//
//   InputError  -> exit 2: bad input or usage; the message names the file and the field/line.
//   NoSolution  -> exit 3: the input was fine but nothing survived (no point, no grasp, no path).
// Anything else escaping to main() is an internal error (exit 1).
#pragma once

#include <stdexcept>
#include <string>

namespace ugrasp {

class InputError : public std::runtime_error {
 public:
  /// `where` is the file (or "--option"); `what` says which field, line or index is wrong.
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what) {}
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

class NoSolution : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ugrasp

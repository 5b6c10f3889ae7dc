// SPDX-License-Identifier: MIT
// The root of Plume's errors. A failed PLUME_CHECK is not one of them (plume/Check.h): it is a
// bug, not bad input, and must not be caught as such.
#pragma once
#include <stdexcept>
#include <string>

namespace plume {

/// Root of every error Plume throws on purpose; each module derives its own.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A malformed command line: a value that does not parse (a number, a size, a step range, a
/// name not among the choices), a missing argument, flags that do not go together. `plume`
/// exits 2 for these, 1 for the other errors (docs/CLI.md, "Exit status").
class UsageError : public Error {
  public:
    using Error::Error;
};

}  // namespace plume

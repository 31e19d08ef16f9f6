#pragma once
// The exception every avsa module throws for bad input or a failed resource: its message names
// the file, the field and what was expected, so that the CLI can print it and exit non-zero.
#include <stdexcept>
#include <string>

namespace avsa {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace avsa

// The one exception type of the project: a broken contract (bad input, wrong size, NaN, missing
// file). Expected outcomes (an infeasible grasp, an unbounded direction) are values, never this.
#pragma once

#include <stdexcept>
#include <string>

namespace tvmmp {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace tvmmp

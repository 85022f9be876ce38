#pragma once
#include <stdexcept>

namespace shoal {

/// Bad input: the message names the problem; the exit status is 2 and no file was touched.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace shoal

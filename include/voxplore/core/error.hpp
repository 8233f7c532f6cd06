// Error types thrown at voxplore's API boundaries.
#pragma once

#include <stdexcept>
#include <string>

namespace voxplore {

/// Base of every error voxplore throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An argument or setting is out of its allowed range; the message names it, its value and
/// what is allowed.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A file or stream is malformed, truncated or fails its checksum.
class FormatError : public Error {
 public:
  using Error::Error;
};

}  // namespace voxplore

// How much memory this process may still take, and a check that refuses work that would need
// more, before anything is allocated: a grid too large for the machine is an error that names
// the bytes it needs and the limit, not a std::bad_alloc (or the kernel's OOM killer) later.
#pragma once

#include <cstdint>
#include <string>

#include "voxplore/core/error.hpp"

namespace voxplore {

/// Thrown when work would need more memory than the process may take.
class ResourceError : public Error {
 public:
  using Error::Error;
};

/// The tightest memory limit that applies to this process now, in bytes, and what sets it.
struct MemoryLimit {
  std::uint64_t bytes = 0;  ///< what may still be allocated
  std::string source;       ///< e.g. "the address-space limit (ulimit -v) of 6 GB, 0.2 GB of it in use"
};

/// What memoryLimit() reads; kNoMemoryLimit where a limit is not set or cannot be read.
constexpr std::uint64_t kNoMemoryLimit = ~std::uint64_t{0};
struct MemoryReadings {
  std::uint64_t address_space_limit = kNoMemoryLimit;  ///< RLIMIT_AS (soft)
  std::uint64_t data_limit = kNoMemoryLimit;           ///< RLIMIT_DATA (soft)
  std::uint64_t mapped = 0;                            ///< address space mapped now (/proc/self/statm)
  std::uint64_t cgroup_max = kNoMemoryLimit;           ///< /sys/fs/cgroup/memory.max
  std::uint64_t cgroup_current = 0;                    ///< /sys/fs/cgroup/memory.current
  std::uint64_t available = kNoMemoryLimit;            ///< MemAvailable of /proc/meminfo
};

/// This process's readings, now.
MemoryReadings readMemory();

/// The tightest limit the readings give (see memoryLimit()).
MemoryLimit tightestMemoryLimit(const MemoryReadings& r);

/// The smallest of: the address-space and data-segment limits (RLIMIT_AS, RLIMIT_DATA) less
/// the address space already mapped; the cgroup's memory.max less its memory.current; the
/// machine's available memory (MemAvailable). Limits that are not set or cannot be read are
/// skipped; with none readable the result is kNoMemoryLimit ("no known limit").
/// tightestMemoryLimit(readMemory()).
MemoryLimit memoryLimit();

/// Throws ResourceError("<what> needs about <bytes> GB; <limit source> leaves <limit> GB")
/// when `bytes` exceeds memoryLimit().bytes.
void requireMemory(const std::string& what, std::uint64_t bytes);

/// The largest resident set this process has had so far, bytes (getrusage's ru_maxrss); 0
/// where it cannot be read.
std::uint64_t peakResidentBytes();

/// "3.04 GB" (decimal gigabytes, three significant digits; "412 MB" below 1 GB).
std::string formatBytes(std::uint64_t bytes);

}  // namespace voxplore

#include "voxplore/core/memory_budget.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace voxplore {
namespace {

constexpr std::uint64_t kNoLimit = kNoMemoryLimit;

/// Bytes of address space this process has mapped (first field of /proc/self/statm, pages).
std::uint64_t mappedBytes() {
  std::ifstream in("/proc/self/statm");
  std::uint64_t pages = 0;
  if (!(in >> pages)) return 0;
  const long page = sysconf(_SC_PAGESIZE);
  return pages * static_cast<std::uint64_t>(page > 0 ? page : 4096);
}

/// A single unsigned number from a file ("max" or unreadable: kNoLimit).
std::uint64_t readNumber(const char* path) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return kNoLimit;
  try {
    return std::stoull(s);
  } catch (...) {
    return kNoLimit;
  }
}

/// MemAvailable of /proc/meminfo in bytes, kNoLimit if absent.
std::uint64_t memAvailable() {
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  std::uint64_t kb = 0;
  while (in >> key >> kb) {
    std::getline(in, unit);
    if (key == "MemAvailable:") return kb * 1024;
  }
  return kNoLimit;
}

void consider(MemoryLimit* best, std::uint64_t bytes, const std::string& source) {
  if (bytes < best->bytes) {
    best->bytes = bytes;
    best->source = source;
  }
}

}  // namespace

std::string formatBytes(std::uint64_t bytes) {
  char buf[32];
  const double b = static_cast<double>(bytes);
  if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.3g GB", b / 1e9);
  else std::snprintf(buf, sizeof buf, "%.3g MB", b / 1e6);
  return buf;
}

MemoryReadings readMemory() {
  MemoryReadings r;
  r.mapped = mappedBytes();
  struct rlimit lim {};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
    r.address_space_limit = static_cast<std::uint64_t>(lim.rlim_cur);
  if (getrlimit(RLIMIT_DATA, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
    r.data_limit = static_cast<std::uint64_t>(lim.rlim_cur);
  r.cgroup_max = readNumber("/sys/fs/cgroup/memory.max");
  const std::uint64_t cur = readNumber("/sys/fs/cgroup/memory.current");
  r.cgroup_current = cur == kNoLimit ? 0 : cur;
  r.available = memAvailable();
  return r;
}

MemoryLimit tightestMemoryLimit(const MemoryReadings& r) {
  MemoryLimit best;
  best.bytes = kNoLimit;
  best.source = "no known limit";
  const auto left = [](std::uint64_t cap, std::uint64_t used) { return cap > used ? cap - used : 0; };
  if (r.address_space_limit != kNoLimit)
    consider(&best, left(r.address_space_limit, r.mapped),
             "the address-space limit (ulimit -v) of " + formatBytes(r.address_space_limit) + ", " +
                 formatBytes(r.mapped) + " of it in use,");
  // Since Linux 4.7 RLIMIT_DATA counts private writable mappings, most of what is mapped.
  if (r.data_limit != kNoLimit)
    consider(&best, left(r.data_limit, r.mapped),
             "the data-segment limit (ulimit -d) of " + formatBytes(r.data_limit) + ", " + formatBytes(r.mapped) +
                 " mapped,");
  if (r.cgroup_max != kNoLimit)
    consider(&best, left(r.cgroup_max, r.cgroup_current),
             "the cgroup memory limit (memory.max) of " + formatBytes(r.cgroup_max) + ", " +
                 formatBytes(r.cgroup_current) + " of it in use,");
  if (r.available != kNoLimit) consider(&best, r.available, "the machine's available memory (MemAvailable)");
  return best;
}

MemoryLimit memoryLimit() { return tightestMemoryLimit(readMemory()); }

std::uint64_t peakResidentBytes() {
  struct rusage u {};
  if (getrusage(RUSAGE_SELF, &u) != 0 || u.ru_maxrss < 0) return 0;
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024u;  // Linux reports KiB
}

void requireMemory(const std::string& what, std::uint64_t bytes) {
  const MemoryLimit lim = memoryLimit();
  if (bytes <= lim.bytes) return;
  throw ResourceError(what + " needs about " + formatBytes(bytes) + "; " + lim.source + " leaves " +
                      formatBytes(lim.bytes));
}

}  // namespace voxplore

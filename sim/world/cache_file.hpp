// The envelope of the simulator's cache files (observable volume, ground truth):
//   magic (8 bytes) | format version (uint32) | payload length (uint64) | payload | CRC-32
// of every byte before it. Little-endian. A cache that is missing, of another kind or
// version, of a length other than its header says, larger than its reader allows, or fails
// its checksum is not read: the caller recomputes it and writes it again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace voxplore::sim {

/// Checks the envelope of a whole cache file held in memory; on success `payload` holds the
/// payload bytes. `max_payload` bounds what the reader accepts (checked against the header
/// and the buffer before anything is copied).
bool decodeCacheFile(const unsigned char* data, std::size_t size, const char (&magic)[8], std::uint32_t version,
                     std::uint64_t max_payload, std::vector<unsigned char>* payload);

/// Reads `path` (false if missing or unreadable, or larger than the envelope of max_payload:
/// checked on the file's size before it is read) and decodes it.
bool readCacheFile(const std::string& path, const char (&magic)[8], std::uint32_t version, std::uint64_t max_payload,
                   std::vector<unsigned char>* payload);

/// The whole file (envelope around `payload`).
std::vector<unsigned char> encodeCacheFile(const char (&magic)[8], std::uint32_t version,
                                           const std::vector<unsigned char>& payload);

/// Writes the file atomically (a temporary file renamed over `path`, so a concurrent reader
/// sees all or nothing), creating `dir`. A cache that cannot be written is not an error: the
/// next run computes it again. Returns whether it was written.
bool writeCacheFile(const std::string& dir, const std::string& path, const char (&magic)[8], std::uint32_t version,
                    const std::vector<unsigned char>& payload);

/// Bounded little-endian reads from a payload: every get fails (returns false) past the end.
class PayloadReader {
 public:
  PayloadReader(const unsigned char* p, std::size_t n) : p_(p), n_(n) {}
  template <typename T>
  bool get(T* v) {
    if (sizeof(T) > n_ - pos_) return false;
    std::memcpy(v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  /// Bytes not read yet.
  std::size_t remaining() const { return n_ - pos_; }

 private:
  const unsigned char* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

/// Appends little-endian values to a payload.
class PayloadWriter {
 public:
  template <typename T>
  void put(const T& v) {
    const auto* b = reinterpret_cast<const unsigned char*>(&v);
    bytes.insert(bytes.end(), b, b + sizeof(T));
  }
  void putBytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    bytes.insert(bytes.end(), b, b + n);
  }
  std::vector<unsigned char> bytes;
};

}  // namespace voxplore::sim

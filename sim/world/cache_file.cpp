#include "sim/world/cache_file.hpp"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "voxplore/core/crc32.hpp"

namespace voxplore::sim {
namespace {

constexpr std::size_t kHeaderBytes = 8 + 4 + 8;
constexpr std::size_t kEnvelopeBytes = kHeaderBytes + 4;

}  // namespace

bool decodeCacheFile(const unsigned char* data, std::size_t size, const char (&magic)[8], std::uint32_t version,
                     std::uint64_t max_payload, std::vector<unsigned char>* payload) {
  if (size < kEnvelopeBytes || std::memcmp(data, magic, 8) != 0) return false;
  std::uint32_t v = 0;
  std::uint64_t len = 0;
  std::memcpy(&v, data + 8, 4);
  std::memcpy(&len, data + 12, 8);
  if (v != version || len > max_payload || len != size - kEnvelopeBytes) return false;
  std::uint32_t stored = 0;
  std::memcpy(&stored, data + size - 4, 4);
  if (crc32(data, size - 4) != stored) return false;
  payload->assign(data + kHeaderBytes, data + kHeaderBytes + len);
  return true;
}

bool readCacheFile(const std::string& path, const char (&magic)[8], std::uint32_t version, std::uint64_t max_payload,
                   std::vector<unsigned char>* payload) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size < kEnvelopeBytes || size - kEnvelopeBytes > max_payload) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in || in.peek() != std::char_traits<char>::eof()) return false;  // changed while read
  return decodeCacheFile(bytes.data(), bytes.size(), magic, version, max_payload, payload);
}

std::vector<unsigned char> encodeCacheFile(const char (&magic)[8], std::uint32_t version,
                                           const std::vector<unsigned char>& payload) {
  PayloadWriter w;
  w.putBytes(magic, 8);
  w.put(version);
  w.put(static_cast<std::uint64_t>(payload.size()));
  w.bytes.reserve(payload.size() + kEnvelopeBytes);
  w.putBytes(payload.data(), payload.size());
  w.put(crc32(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

bool writeCacheFile(const std::string& dir, const std::string& path, const char (&magic)[8], std::uint32_t version,
                    const std::vector<unsigned char>& payload) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::vector<unsigned char> bytes = encodeCacheFile(magic, version, payload);
  // A name of our own per process: two runs writing the same cache do not mix their bytes.
  const std::string tmp = path + ".tmp" + std::to_string(static_cast<unsigned long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return false;
    }
  }
  std::filesystem::rename(tmp, path, ec);
  const bool ok = !ec;
  if (!ok) std::filesystem::remove(tmp, ec);
  return ok;
}

}  // namespace voxplore::sim

// Base64 decoding for the suites (the JSON messages' binary fields), written from RFC 4648.
#pragma once

#include <cstdint>
#include <string>

namespace voxplore::test {

/// Base64 (RFC 4648) decoded, for the JSON messages' binary fields.
inline std::string decode64(const std::string& s) {
  static const std::string kA = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<std::uint32_t>(kA.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

}  // namespace voxplore::test

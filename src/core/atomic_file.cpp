#include "voxplore/core/atomic_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "voxplore/core/error.hpp"

namespace voxplore {

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp";
  std::error_code ec;
  try {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw Error("cannot write " + path + " (cannot create " + tmp + ")");
    write(f);
    f.flush();
    f.close();
    if (!f) throw Error("writing " + path + " failed (disk full?)");
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    throw Error("writing " + path + " failed: cannot rename its temporary file (" + why + ")");
  }
}

void writeFileAtomically(const std::string& path, const std::string& bytes) {
  writeFileAtomically(path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

}  // namespace voxplore

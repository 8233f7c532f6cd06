// The output schema of docs/outputs.md as the tests read it: per "## <file>" section, the
// rows "| `name` | when | unit | definition |" in order, and the keys and columns of written
// files to check against them.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace voxplore::testing {

struct Field {
  std::string name;
  std::string when;
};

/// The tables of docs/outputs.md (VOXPLORE_DOCS_DIR): section title → its keys or columns
/// with their condition. Empty when the page cannot be read (the caller's checks then fail).
inline std::map<std::string, std::vector<Field>> outputSchema(const std::string& docs_dir) {
  std::ifstream f(docs_dir + "/outputs.md");
  std::map<std::string, std::vector<Field>> out;
  std::string line, file;
  while (std::getline(f, line)) {
    if (line.rfind("## ", 0) == 0) {
      file = line.substr(3);
      continue;
    }
    if (file.empty() || line.rfind("| `", 0) != 0) continue;
    const std::size_t end = line.find('`', 3);
    const std::size_t bar = line.find('|', end);
    const std::size_t bar2 = line.find('|', bar + 1);
    std::string when = line.substr(bar + 1, bar2 - bar - 1);
    when.erase(0, when.find_first_not_of(' '));
    when.erase(when.find_last_not_of(' ') + 1);
    out[file].push_back({line.substr(3, end - 3), when});
  }
  return out;
}

/// The names of the fields whose condition is one of `conditions`, in the table's order.
inline std::vector<std::string> expectedFields(const std::vector<Field>& fields, const std::vector<std::string>& conditions) {
  std::vector<std::string> names;
  for (const Field& f : fields)
    for (const std::string& c : conditions)
      if (f.when == c) names.push_back(f.name);
  return names;
}

/// Keys in file order, nested maps as parent.child.
inline void flattenKeys(const YAML::Node& n, const std::string& prefix, std::vector<std::string>* keys) {
  for (const auto& kv : n) {
    const std::string k = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap()) flattenKeys(kv.second, k + ".", keys);
    else keys->push_back(k);
  }
}

inline std::vector<std::string> jsonKeys(const std::filesystem::path& p) {
  std::vector<std::string> keys;
  flattenKeys(YAML::LoadFile(p.string()), "", &keys);
  return keys;
}

inline std::vector<std::string> csvHeader(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::string line, col;
  std::getline(f, line);
  std::vector<std::string> cols;
  std::stringstream ss(line);
  while (std::getline(ss, col, ',')) cols.push_back(col);
  return cols;
}

}  // namespace voxplore::testing

// Reading the applications' YAML settings strictly: every value checked for its type and
// range, every error naming the file, the line and the key (FormatError). Shared by
// voxplore-map and voxplore-onboard.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "voxplore/core/pose.hpp"

namespace voxplore::yaml_fields {

/// Throws FormatError "<name>, line <n>: <what>".
[[noreturn]] void fail(const std::string& name, const YAML::Node& n, const std::string& what);
double number(const std::string& name, const YAML::Node& n, const std::string& key);
int integer(const std::string& name, const YAML::Node& n, const std::string& key);
bool boolean(const std::string& name, const YAML::Node& n, const std::string& key);
std::string text(const std::string& name, const YAML::Node& n, const std::string& key);
Vec3 vec3(const std::string& name, const YAML::Node& n, const std::string& key);
/// The key of a map entry (a scalar).
std::string keyOf(const std::string& name, const YAML::const_iterator& it);
void requireMap(const std::string& name, const YAML::Node& n, const std::string& what);
/// Parses YAML text (FormatError "<name>: not valid YAML: ..." otherwise).
YAML::Node load(const std::string& text, const std::string& name);

}  // namespace voxplore::yaml_fields

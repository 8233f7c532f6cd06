#include "yaml_fields.hpp"

#include <cmath>
#include <cstdlib>

#include "voxplore/core/error.hpp"

namespace voxplore::yaml_fields {

void fail(const std::string& name, const YAML::Node& n, const std::string& what) {
  throw FormatError(name + ", line " + std::to_string(n.Mark().line + 1) + ": " + what);
}

double number(const std::string& name, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(name, n, key + " must be a number");
  const std::string s = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) fail(name, n, key + " = '" + s + "' is not a finite number");
  return v;
}

int integer(const std::string& name, const YAML::Node& n, const std::string& key) {
  const double v = number(name, n, key);
  if (v != std::floor(v) || std::abs(v) > 1e9) fail(name, n, key + " must be a whole number");
  return static_cast<int>(v);
}

bool boolean(const std::string& name, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(name, n, key + " must be true or false");
  const std::string s = n.Scalar();
  if (s == "true") return true;
  if (s == "false") return false;
  fail(name, n, key + " = '" + s + "' must be true or false");
}

std::string text(const std::string& name, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(name, n, key + " must be a string");
  return n.Scalar();
}

Vec3 vec3(const std::string& name, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) fail(name, n, key + " must be [x, y, z]");
  return Vec3(number(name, n[0], key), number(name, n[1], key), number(name, n[2], key));
}

std::string keyOf(const std::string& name, const YAML::const_iterator& it) {
  if (!it->first.IsScalar()) fail(name, it->first, "a key must be a name");
  return it->first.Scalar();
}

void requireMap(const std::string& name, const YAML::Node& n, const std::string& what) {
  if (!n.IsMap()) fail(name, n, what + " must be a map of settings");
}

YAML::Node load(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FormatError(name + ": not valid YAML: " + e.what());
  }
}

}  // namespace voxplore::yaml_fields

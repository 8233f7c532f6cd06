#include "voxplore/links/mavlink/message_def.hpp"

#include <algorithm>
#include <cstring>

#include "voxplore/core/error.hpp"
#include "voxplore/links/mavlink/checksum.hpp"

namespace voxplore::mavlink {

std::size_t fieldTypeSize(FieldType type) {
  switch (type) {
    case FieldType::kUint8:
    case FieldType::kInt8:
    case FieldType::kChar:
      return 1;
    case FieldType::kUint16:
    case FieldType::kInt16:
      return 2;
    case FieldType::kUint32:
    case FieldType::kInt32:
    case FieldType::kFloat:
      return 4;
    case FieldType::kUint64:
    case FieldType::kInt64:
    case FieldType::kDouble:
      return 8;
  }
  return 1;
}

const char* fieldTypeName(FieldType type) {
  switch (type) {
    case FieldType::kUint8: return "uint8_t";
    case FieldType::kInt8: return "int8_t";
    case FieldType::kUint16: return "uint16_t";
    case FieldType::kInt16: return "int16_t";
    case FieldType::kUint32: return "uint32_t";
    case FieldType::kInt32: return "int32_t";
    case FieldType::kUint64: return "uint64_t";
    case FieldType::kInt64: return "int64_t";
    case FieldType::kFloat: return "float";
    case FieldType::kDouble: return "double";
    case FieldType::kChar: return "char";
  }
  return "?";
}

MessageDef::MessageDef(std::uint32_t id, std::string name, std::vector<FieldDef> declared)
    : id_(id), name_(std::move(name)) {
  if (declared.empty()) throw InvalidArgument("MAVLink message " + name_ + ": no fields");
  if (id_ > 0xFFFFFF) throw InvalidArgument("MAVLink message " + name_ + ": id " + std::to_string(id_) + " over 24 bits");
  bool in_extensions = false;
  for (const FieldDef& f : declared) {
    if (f.extension) in_extensions = true;
    else if (in_extensions)
      throw InvalidArgument("MAVLink message " + name_ + ": base field " + f.name + " declared after an extension");
  }
  // Wire order (MAVLink serialisation): base fields by element size, largest first, keeping
  // the declaration order among equal sizes; then the extensions as declared.
  std::vector<FieldDef> base, ext;
  for (const FieldDef& f : declared) (f.extension ? ext : base).push_back(f);
  std::stable_sort(base.begin(), base.end(),
                   [](const FieldDef& a, const FieldDef& b) { return fieldTypeSize(a.type) > fieldTypeSize(b.type); });
  fields_ = base;
  fields_.insert(fields_.end(), ext.begin(), ext.end());
  std::size_t offset = 0;
  for (FieldDef& f : fields_) {
    f.wire_offset = offset;
    offset += f.wireSize();
    if (!f.extension) min_length_ = offset;
  }
  max_length_ = offset;
  if (max_length_ > kMaxPayload)
    throw InvalidArgument("MAVLink message " + name_ + ": payload of " + std::to_string(max_length_) + " bytes, over 255");

  std::uint16_t crc = kChecksumInit;
  auto text = [&crc](const std::string& s) { crc = checksum(s.data(), s.size(), crc); };
  text(name_ + " ");
  for (const FieldDef& f : fields_) {
    if (f.extension) continue;
    text(std::string(fieldTypeName(f.type)) + " ");
    text(f.name + " ");
    if (f.array_length > 0) crc = checksumAccumulate(std::uint8_t(f.array_length), crc);
  }
  crc_extra_ = std::uint8_t((crc & 0xFF) ^ (crc >> 8));
  const auto byteField = [this](const char* name) -> std::optional<std::size_t> {
    const FieldDef* f = field(name);
    if (f == nullptr || f->type != FieldType::kUint8 || f->array_length != 0) return std::nullopt;
    return f->wire_offset;
  };
  target_system_at_ = byteField("target_system");
  if (target_system_at_) target_component_at_ = byteField("target_component");
}

const FieldDef* MessageDef::field(const std::string& name) const {
  for (const FieldDef& f : fields_)
    if (f.name == name) return &f;
  return nullptr;
}

namespace {
bool hostIsLittleEndian() {
  const std::uint16_t probe = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}
}  // namespace

// Little-endian on every host, element by element: on a big-endian host the value copied into
// the low addresses of a 64-bit word sits in its high bytes.
void MessageDef::pack(const void* object, std::uint8_t* payload) const {
  const auto* base = static_cast<const std::uint8_t*>(object);
  const bool little = hostIsLittleEndian();
  for (const FieldDef& f : fields_) {
    const std::size_t size = fieldTypeSize(f.type);
    for (std::size_t e = 0; e < f.elementCount(); ++e) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, base + f.struct_offset + e * size, size);
      if (!little) bits >>= 8 * (8 - size);
      for (std::size_t k = 0; k < size; ++k) payload[f.wire_offset + e * size + k] = std::uint8_t(bits >> (8 * k));
    }
  }
}

void MessageDef::unpack(const std::uint8_t* payload, void* object) const {
  auto* base = static_cast<std::uint8_t*>(object);
  const bool little = hostIsLittleEndian();
  for (const FieldDef& f : fields_) {
    const std::size_t size = fieldTypeSize(f.type);
    for (std::size_t e = 0; e < f.elementCount(); ++e) {
      std::uint64_t bits = 0;
      for (std::size_t k = 0; k < size; ++k) bits |= std::uint64_t(payload[f.wire_offset + e * size + k]) << (8 * k);
      if (!little) bits <<= 8 * (8 - size);
      std::memcpy(base + f.struct_offset + e * size, &bits, size);
    }
  }
}

std::optional<std::pair<std::uint8_t, std::uint8_t>> MessageDef::target(const std::uint8_t* payload) const {
  if (!target_system_at_) return std::nullopt;
  return std::make_pair(payload[*target_system_at_], target_component_at_ ? payload[*target_component_at_] : std::uint8_t(0));
}

}  // namespace voxplore::mavlink

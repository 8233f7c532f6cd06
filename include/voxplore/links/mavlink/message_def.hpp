// A MAVLink message described once, as its fields in XML declaration order: from that list
// come the wire order (base fields sorted by element size, largest first, stable; extension
// fields after them in declaration order), the payload lengths and CRC_EXTRA, and the packing
// of a C++ struct into a little-endian payload and back. No generated code and no copied
// tables: each message of messages.hpp writes its list once, and a test derives CRC_EXTRA
// from it and compares it with the published value.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace voxplore::mavlink {

/// The largest payload of a frame.
constexpr std::size_t kMaxPayload = 255;

enum class FieldType : std::uint8_t { kUint8, kInt8, kUint16, kInt16, kUint32, kInt32, kUint64, kInt64, kFloat, kDouble, kChar };

std::size_t fieldTypeSize(FieldType type);
/// The type's name in the message definitions ("uint8_t", "float", "char").
const char* fieldTypeName(FieldType type);

struct FieldDef {
  std::string name;
  FieldType type = FieldType::kUint8;
  std::size_t array_length = 0;  ///< 0: a scalar
  bool extension = false;        ///< declared after <extensions/>
  std::size_t struct_offset = 0; ///< of the member in the C++ struct
  std::size_t wire_offset = 0;   ///< in the payload (set by MessageDef)

  std::size_t elementCount() const { return array_length == 0 ? 1 : array_length; }
  std::size_t wireSize() const { return fieldTypeSize(type) * elementCount(); }
};

class MessageDef {
 public:
  /// `declared`: the fields in declaration order (extensions last). Throws InvalidArgument
  /// for an empty list, a payload over 255 bytes or a base field after an extension.
  MessageDef(std::uint32_t id, std::string name, std::vector<FieldDef> declared);

  std::uint32_t id() const { return id_; }
  const std::string& name() const { return name_; }
  /// In wire order.
  const std::vector<FieldDef>& fields() const { return fields_; }
  const FieldDef* field(const std::string& name) const;
  /// The base fields' payload length (what MAVLink v1 carries).
  std::size_t minLength() const { return min_length_; }
  /// With the extensions.
  std::size_t maxLength() const { return max_length_; }
  /// The MAVLink rule: X.25 CRC of "NAME " then, per base field in wire order, "type name "
  /// and the array length as one byte for arrays; folded to 8 bits (low ^ high).
  std::uint8_t crcExtra() const { return crc_extra_; }

  /// Writes the struct at `object` into payload[0, maxLength()) (little-endian).
  void pack(const void* object, std::uint8_t* payload) const;
  /// Reads payload[0, maxLength()) (already zero-filled past the received length).
  void unpack(const std::uint8_t* payload, void* object) const;

  /// The target (system, component) of a payload for messages that carry one (fields
  /// target_system / target_component); nullopt for broadcast messages.
  std::optional<std::pair<std::uint8_t, std::uint8_t>> target(const std::uint8_t* payload) const;

 private:
  std::uint32_t id_;
  std::string name_;
  std::vector<FieldDef> fields_;
  std::size_t min_length_ = 0, max_length_ = 0;
  std::uint8_t crc_extra_ = 0;
  std::optional<std::size_t> target_system_at_, target_component_at_;  ///< wire offsets
};

namespace detail {
template <class T> struct FieldTypeOf;
template <> struct FieldTypeOf<std::uint8_t> { static constexpr FieldType value = FieldType::kUint8; };
template <> struct FieldTypeOf<std::int8_t> { static constexpr FieldType value = FieldType::kInt8; };
template <> struct FieldTypeOf<std::uint16_t> { static constexpr FieldType value = FieldType::kUint16; };
template <> struct FieldTypeOf<std::int16_t> { static constexpr FieldType value = FieldType::kInt16; };
template <> struct FieldTypeOf<std::uint32_t> { static constexpr FieldType value = FieldType::kUint32; };
template <> struct FieldTypeOf<std::int32_t> { static constexpr FieldType value = FieldType::kInt32; };
template <> struct FieldTypeOf<std::uint64_t> { static constexpr FieldType value = FieldType::kUint64; };
template <> struct FieldTypeOf<std::int64_t> { static constexpr FieldType value = FieldType::kInt64; };
template <> struct FieldTypeOf<float> { static constexpr FieldType value = FieldType::kFloat; };
template <> struct FieldTypeOf<double> { static constexpr FieldType value = FieldType::kDouble; };
template <> struct FieldTypeOf<char> { static constexpr FieldType value = FieldType::kChar; };

template <class V> struct Shape {
  using Element = V;
  static constexpr std::size_t length = 0;
};
template <class T, std::size_t N> struct Shape<std::array<T, N>> {
  using Element = T;
  static constexpr std::size_t length = N;
};

template <class M, class V> std::size_t offsetOf(V M::*member) {
  static_assert(std::is_standard_layout<M>::value, "a message struct must be standard-layout");
  static const M probe{};
  return std::size_t(reinterpret_cast<const char*>(&(probe.*member)) - reinterpret_cast<const char*>(&probe));
}
}  // namespace detail

/// A field of message struct M: `field("x", &LocalPositionNed::x)`.
template <class M, class V> FieldDef field(const char* name, V M::*member) {
  FieldDef f;
  f.name = name;
  f.type = detail::FieldTypeOf<typename detail::Shape<V>::Element>::value;
  f.array_length = detail::Shape<V>::length;
  f.struct_offset = detail::offsetOf(member);
  return f;
}
/// A field declared after <extensions/>.
template <class M, class V> FieldDef extension(const char* name, V M::*member) {
  FieldDef f = field(name, member);
  f.extension = true;
  return f;
}

}  // namespace voxplore::mavlink

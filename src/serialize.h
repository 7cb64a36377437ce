// SPDX-License-Identifier: MIT
//
// The binary container of saved assets and saved states (internal): a 4-byte magic, a format
// version, tagged sections (tag, byte size, payload), then a trailer holding a 64-bit checksum
// of everything before it (checksum()). Every number is little-endian, written byte by byte, so a file means
// the same on every host. Reading never trusts a count: an array longer than the bytes left is
// refused before anything is allocated, so a hostile file allocates at most about its own size.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim::detail {

/// Files are little-endian; on such a host, arrays of packed records copy in bulk.
constexpr bool kLittleEndianHost = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

/// 64-bit FNV-1a, byte by byte (fingerprints of small things).
std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size);
/// The container's checksum: four independent lanes of 8-byte words, each multiplied, rotated
/// and multiplied again, then folded together with the length; about a byte per 0.3 ns, where
/// a byte-serial FNV-1a took 1.2 (it was 72 % of loading an asset). It detects corruption; it is
/// no defence against a forger.
std::uint64_t checksum(const std::uint8_t* data, std::size_t size);

constexpr std::uint32_t make_tag(const char (&name)[5]) {
  return std::uint32_t(std::uint8_t(name[0])) | std::uint32_t(std::uint8_t(name[1])) << 8 |
         std::uint32_t(std::uint8_t(name[2])) << 16 | std::uint32_t(std::uint8_t(name[3])) << 24;
}

class ByteWriter {
 public:
  /// Starts a container: magic and version.
  ByteWriter(std::vector<std::uint8_t>& out, std::uint32_t magic, std::uint32_t version);

  void u8(std::uint8_t v) { m_out.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void i32(std::int32_t v) { put(static_cast<std::uint32_t>(v), 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void f32(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  }
  void string(const std::string& s);
  /// Raw bytes (a caller that knows they are already in the file's byte order).
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    m_out.insert(m_out.end(), p, p + size);
  }

  /// Opens a section; its size is written by end_section.
  void begin_section(std::uint32_t tag);
  void end_section();
  /// Writes the trailer (checksum). Nothing may be written after it.
  void finish();

 private:
  void put(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) m_out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& m_out;
  std::size_t m_begin = 0;    // where this container starts in m_out
  std::size_t m_section = 0;  // where the open section's size goes
};

/// Reads one container. Every read fails softly: after the first failure ok() is false and
/// every later read returns zeros, so a parser checks ok() once per section, not per number.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : m_data(data), m_end(size) {}

  /// Checks magic, version and checksum; `what` names the file kind in the messages.
  Status open(std::uint32_t magic, std::uint32_t version, const char* what);
  /// The next section's tag, or false at the trailer; the section is then read up to its end.
  bool next_section(std::uint32_t& tag);
  /// True when the section just read was used exactly; call before the next section.
  bool end_section();

  std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::uint64_t u64() { return get(8); }
  float f32() {
    const std::uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  double f64() {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  bool string(std::string& s);
  /// Raw bytes into `data` (the caller checked the count); fails past the section's end.
  bool bytes(void* data, std::size_t size) {
    if (!m_ok || m_section_end - m_pos < size) return m_ok = false;
    if (size > 0) std::memcpy(data, m_data + m_pos, size);  // an empty array's data() may be null
    m_pos += size;
    return true;
  }
  /// A count of elements of at least `min_element_bytes` each: fails (and returns 0) when they
  /// cannot fit in what is left of the section, or exceed `limit`.
  std::size_t count(std::size_t min_element_bytes, std::size_t limit = ~std::size_t(0));

  bool ok() const { return m_ok; }
  void fail() { m_ok = false; }

 private:
  std::uint64_t get(int bytes);
  const std::uint8_t* m_data;
  std::size_t m_pos = 0, m_end = 0;     // m_end: the trailer once opened
  std::size_t m_section_end = 0;
  bool m_ok = true;
};

}  // namespace clothsim::detail

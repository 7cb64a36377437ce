// SPDX-License-Identifier: MIT
#include "serialize.h"

namespace clothsim::detail {

namespace {
constexpr std::uint32_t kTrailerTag = make_tag("END ");
constexpr std::size_t kHeaderBytes = 8, kTrailerBytes = 12;
}  // namespace

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

namespace {
constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ull, kPrime2 = 0xC2B2AE3D27D4EB4Full, kPrime3 = 0x165667B19E3779F9ull;
std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
std::uint64_t load64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t(p[i]) << (8 * i);  // little-endian on every host
  return v;
}
std::uint64_t mix(std::uint64_t lane, std::uint64_t word) { return rotl(lane + word * kPrime2, 31) * kPrime1; }
}  // namespace

std::uint64_t checksum(const std::uint8_t* data, std::size_t size) {
  std::uint64_t lane[4] = {kPrime1 + kPrime2, kPrime2, 0, kPrime3};
  std::size_t i = 0;
  for (; i + 32 <= size; i += 32)
    for (int k = 0; k < 4; ++k) lane[k] = mix(lane[k], load64(data + i + 8 * std::size_t(k)));
  std::uint64_t h = rotl(lane[0], 1) + rotl(lane[1], 7) + rotl(lane[2], 12) + rotl(lane[3], 18);
  for (int k = 0; k < 4; ++k) h = (h ^ mix(0, lane[k])) * kPrime1 + kPrime3;
  h += size;
  for (; i + 8 <= size; i += 8) h = rotl(h ^ mix(0, load64(data + i)), 27) * kPrime1 + kPrime3;
  for (; i < size; ++i) h = rotl(h ^ (std::uint64_t(data[i]) * kPrime3), 11) * kPrime1;
  h ^= h >> 33;
  h *= kPrime2;
  h ^= h >> 29;
  h *= kPrime3;
  return h ^ (h >> 32);
}

ByteWriter::ByteWriter(std::vector<std::uint8_t>& out, std::uint32_t magic, std::uint32_t version)
    : m_out(out), m_begin(out.size()) {
  u32(magic);
  u32(version);
}

void ByteWriter::string(const std::string& s) {
  u32(static_cast<std::uint32_t>(s.size()));
  m_out.insert(m_out.end(), s.begin(), s.end());
}

void ByteWriter::begin_section(std::uint32_t tag) {
  u32(tag);
  m_section = m_out.size();
  u64(0);
}

void ByteWriter::end_section() {
  const std::uint64_t size = m_out.size() - (m_section + 8);
  for (int i = 0; i < 8; ++i) m_out[m_section + std::size_t(i)] = static_cast<std::uint8_t>(size >> (8 * i));
}

void ByteWriter::finish() {
  u32(kTrailerTag);
  u64(checksum(m_out.data() + m_begin, m_out.size() - m_begin));
}

Status ByteReader::open(std::uint32_t magic, std::uint32_t version, const char* what) {
  const std::size_t size = m_end;
  const std::string kind(what);
  if (size < kHeaderBytes + kTrailerBytes) return make_error(ErrorCode::kParseError, kind + ": truncated (" + std::to_string(size) + " bytes)");
  m_section_end = size;
  if (u32() != magic) return make_error(ErrorCode::kParseError, kind + ": not a clothsim " + kind + " (wrong magic number)");
  const std::uint32_t found = u32();
  if (found != version)
    return make_error(ErrorCode::kUnsupported, kind + ": written by format version " + std::to_string(found) +
                                                   "; this library reads version " + std::to_string(version) +
                                                   " only: re-cook it from its sources (old versions are not migrated)");
  m_pos = size - kTrailerBytes;
  const std::uint32_t trailer = u32();
  const std::uint64_t stored = u64();
  if (trailer != kTrailerTag || stored != checksum(m_data, size - 8))
    return make_error(ErrorCode::kParseError, kind + ": corrupt or truncated (checksum mismatch)");
  m_pos = kHeaderBytes;
  m_end = m_section_end = size - kTrailerBytes;
  return {};
}

bool ByteReader::next_section(std::uint32_t& tag) {
  m_section_end = m_end;
  if (!m_ok || m_pos == m_end) return false;
  tag = u32();
  const std::uint64_t size = u64();
  if (!m_ok || size > m_end - m_pos) {
    m_ok = false;
    return false;
  }
  m_section_end = m_pos + static_cast<std::size_t>(size);
  return true;
}

bool ByteReader::end_section() {
  if (m_pos != m_section_end) m_ok = false;
  m_pos = m_section_end;
  m_section_end = m_end;
  return m_ok;
}

bool ByteReader::string(std::string& s) {
  const std::size_t n = count(1);
  if (!m_ok) return false;
  s.assign(reinterpret_cast<const char*>(m_data + m_pos), n);
  m_pos += n;
  return true;
}

std::size_t ByteReader::count(std::size_t min_element_bytes, std::size_t limit) {
  const std::uint64_t n = u32();
  if (!m_ok || n > limit || n * min_element_bytes > m_section_end - m_pos) {
    m_ok = false;
    return 0;
  }
  return static_cast<std::size_t>(n);
}

std::uint64_t ByteReader::get(int bytes) {
  if (!m_ok || m_section_end - m_pos < std::size_t(bytes)) {
    m_ok = false;
    return 0;
  }
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint64_t(m_data[m_pos + std::size_t(i)]) << (8 * i);
  m_pos += std::size_t(bytes);
  return v;
}

}  // namespace clothsim::detail

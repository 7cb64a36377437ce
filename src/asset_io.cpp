// SPDX-License-Identifier: MIT
//
// Saved assets (save_asset / load_asset): a GarmentAsset in the container of serialize.h, one
// tagged section per part. Each section's fields are listed once (the *_fields templates) and
// read and written through the same list. The cooked parts that are expensive to redo (XPBD's
// colour order, fast mass-spring's fill-reducing permutation) are saved too and checked on
// load; the cheap ones are derived again. A loaded asset passes validate_asset before anything
// uses it, so a hostile file gives an error, never a crash.
#include <cstddef>
#include <istream>
#include <iterator>
#include <ostream>
#include <type_traits>

#include "clothsim/asset.h"
#include "serialize.h"
#include "simulation_asset.h"

namespace clothsim {

namespace {

using detail::ByteReader;
using detail::ByteWriter;
using detail::make_tag;

constexpr std::uint32_t kAssetMagic = make_tag("CLSA");
/// Bump whenever a section's fields change: old files are then refused with "re-cook".
constexpr std::uint32_t kAssetVersion = 2;  // 2: the XPBD layout's parts

// --- element codecs: put / get and the fewest bytes an element takes in a file ----------------

void put(ByteWriter& w, float v) { w.f32(v); }
void put(ByteWriter& w, std::int32_t v) { w.i32(v); }
void put(ByteWriter& w, std::uint32_t v) { w.u32(v); }
void put(ByteWriter& w, bool v) { w.u8(v ? 1 : 0); }
void put(ByteWriter& w, ShapeType v) { w.u8(static_cast<std::uint8_t>(v)); }
void put(ByteWriter& w, const std::string& v) { w.string(v); }
template <int N>
void put(ByteWriter& w, const Eigen::Matrix<Real, N, 1>& v) {
  for (int i = 0; i < N; ++i) w.f32(v[i]);
}
void put(ByteWriter& w, const Transform& t) {
  for (int i = 0; i < 12; ++i) w.f32(t.matrix()(i % 3, i / 3));
}
// The element-wise path of packed records serves big-endian hosts only.
[[maybe_unused]] void put(ByteWriter& w, const Triangle& t) {
  for (std::uint32_t v : t.v) w.u32(v);
}
[[maybe_unused]] void put(ByteWriter& w, const SkinWeights& s) {
  for (std::uint16_t j : s.joints) w.u16(j);
  for (Real x : s.weights) w.f32(x);
}

void get(ByteReader& r, float& v) { v = r.f32(); }
[[maybe_unused]] void get(ByteReader& r, std::uint8_t& v) { v = r.u8(); }
void get(ByteReader& r, std::int32_t& v) { v = r.i32(); }
void get(ByteReader& r, std::uint32_t& v) { v = r.u32(); }
void get(ByteReader& r, bool& v) { v = r.u8() != 0; }
[[maybe_unused]] void get(ByteReader& r, VertexClass& v) { v = static_cast<VertexClass>(r.u8()); }
[[maybe_unused]] void put(ByteWriter& w, std::uint8_t v) { w.u8(v); }
[[maybe_unused]] void put(ByteWriter& w, VertexClass v) { w.u8(static_cast<std::uint8_t>(v)); }
void get(ByteReader& r, ShapeType& v) {
  const std::uint8_t t = r.u8();
  if (t > static_cast<std::uint8_t>(ShapeType::kConvex)) r.fail();
  v = static_cast<ShapeType>(t);
}
void get(ByteReader& r, std::string& v) {
  if (!r.string(v)) r.fail();
}
template <int N>
void get(ByteReader& r, Eigen::Matrix<Real, N, 1>& v) {
  for (int i = 0; i < N; ++i) v[i] = r.f32();
}
void get(ByteReader& r, Transform& t) {
  t = Transform::Identity();
  for (int i = 0; i < 12; ++i) t.matrix()(i % 3, i / 3) = r.f32();
}
[[maybe_unused]] void get(ByteReader& r, Triangle& t) {
  for (std::uint32_t& v : t.v) v = r.u32();
}
[[maybe_unused]] void get(ByteReader& r, SkinWeights& s) {
  for (std::uint16_t& j : s.joints) j = r.u16();
  for (Real& x : s.weights) x = r.f32();
}

// A string costs 4 bytes of length at least; 8 bounds a list of strings' memory at 4× its bytes.
template <class T> constexpr std::size_t kMinBytes = sizeof(T);
template <> constexpr std::size_t kMinBytes<std::string> = 8;
template <> constexpr std::size_t kMinBytes<bool> = 1;
template <> constexpr std::size_t kMinBytes<Transform> = 48;
template <> constexpr std::size_t kMinBytes<SkinWeights> = 24;
template <> constexpr std::size_t kMinBytes<ColliderProxy> = 86;  // fixed fields, an empty name and no points

// Records whose memory is their file layout (the fields of their list, in order, packed, each
// little-endian): arrays of them copy in bulk on a little-endian host.
template <class T> constexpr bool kPacked = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;
template <> constexpr bool kPacked<VertexClass> = true;
template <> constexpr bool kPacked<Vec3> = true;
template <> constexpr bool kPacked<Vec4> = true;
template <> constexpr bool kPacked<Triangle> = true;
template <> constexpr bool kPacked<SkinWeights> = true;
template <> constexpr bool kPacked<ClosestPoint> = true;
template <> constexpr bool kPacked<Backstop> = true;
template <> constexpr bool kPacked<Spring> = true;
template <> constexpr bool kPacked<Tether> = true;
template <> constexpr bool kPacked<DihedralBend> = true;
static_assert(sizeof(Vec3) == 12 && sizeof(Vec4) == 16 && sizeof(Triangle) == 12 && sizeof(SkinWeights) == 24 &&
                  sizeof(ClosestPoint) == 32 && sizeof(Backstop) == 8 && sizeof(Spring) == 16 && sizeof(Tether) == 12 &&
                  sizeof(DihedralBend) == 24,
              "packed records: memory layout = file layout");
static_assert(offsetof(SkinWeights, weights) == 8 && offsetof(ClosestPoint, point) == 16 && offsetof(DihedralBend, rest_angle) == 16,
              "packed records: fields in their list's order");

// --- the two sides of a field list -------------------------------------------------------------

struct Writer;
struct Reader;
template <class IO, class T> void composite(IO& io, T& value);  // structs: their own field lists

struct Writer {
  ByteWriter& w;
  template <class T>
  void operator()(const T& value) {
    if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string> && !std::is_same_v<T, Transform> &&
                  !std::is_same_v<T, Triangle> && !std::is_same_v<T, SkinWeights> && !std::is_base_of_v<Eigen::EigenBase<T>, T>)
      composite(*this, const_cast<T&>(value));  // the field list only reads through a Writer
    else
      put(w, value);
  }
  template <class T>
  void operator()(const std::vector<T>& values) {
    w.u32(static_cast<std::uint32_t>(values.size()));
    if constexpr (kPacked<T> && detail::kLittleEndianHost)
      w.bytes(values.data(), values.size() * sizeof(T));
    else
      for (const T& v : values) (*this)(v);
  }
  void operator()(const std::size_t& v) { w.u64(v); }
};

struct Reader {
  ByteReader& r;
  template <class T>
  void operator()(T& value) {
    if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string> && !std::is_same_v<T, Transform> &&
                  !std::is_same_v<T, Triangle> && !std::is_same_v<T, SkinWeights> && !std::is_base_of_v<Eigen::EigenBase<T>, T>)
      composite(*this, value);
    else
      get(r, value);
  }
  template <class T>
  void operator()(std::vector<T>& values) {
    const std::size_t n = r.count(kMinBytes<T>);
    if (!r.ok()) return;
    values.resize(n);
    if constexpr (kPacked<T> && detail::kLittleEndianHost) {
      r.bytes(values.data(), n * sizeof(T));
      return;
    }
    for (T& v : values) {
      (*this)(v);
      if (!r.ok()) return;
    }
  }
  void operator()(std::size_t& v) { v = static_cast<std::size_t>(r.u64()); }
};

// --- field lists --------------------------------------------------------------------------------

template <class IO>
void fields(IO& io, ClosestPoint& p) {
  io(p.triangle);
  io(p.barycentric);
  io(p.point);
  io(p.distance);
}
template <class IO>
void fields(IO& io, Backstop& b) {
  io(b.offset);
  io(b.radius);
}
template <class IO>
void fields(IO& io, Spring& s) {
  io(s.a);
  io(s.b);
  io(s.rest_length);
  io(s.stiffness);
}
template <class IO>
void fields(IO& io, Tether& t) {
  io(t.particle);
  io(t.anchor);
  io(t.max_length);
}
template <class IO>
void fields(IO& io, DihedralBend& d) {
  io(d.a);
  io(d.b);
  io(d.c);
  io(d.d);
  io(d.rest_angle);
  io(d.stiffness);
}
template <class IO>
void fields(IO& io, ColliderProxy& p) {
  io(p.name);
  io(p.shape.type);
  io(p.shape.radius);
  io(p.shape.radius_top);
  io(p.shape.half_height);
  io(p.shape.half_extents);
  io(p.shape.points);
  io(p.joint);
  io(p.local);
  io(p.fitted);
}
template <class IO, class T>
void composite(IO& io, T& value) {
  fields(io, value);
}

template <class IO>
void mesh_fields(IO& io, GarmentAsset& a) {
  io(a.mesh.positions);
  io(a.mesh.triangles);
  io(a.mesh.colors);
}
template <class IO>
void skeleton_fields(IO& io, GarmentAsset& a) {
  io(a.joint_count);
  io(a.inverse_bind);
  io(a.joint_parents);
  io(a.skin);
  io(a.bind_body_normals);
}
template <class IO>
void region_fields(IO& io, GarmentAsset& a) {
  RegionMap& r = a.regions;
  io(r.vertex_class);
  io(r.sleeve_joint);
  io(r.triangle_tight);
  io(r.body_distance);
  io(r.body_point);
  io(r.control_distance);
  io(r.nearest_control);
  io(r.max_distance);
  io(r.backstop);
  io(r.mean_distance);
  io(r.threshold);
}
template <class IO>
void network_fields(IO& io, GarmentAsset& a) {
  SpringNetwork& n = a.network;
  io(n.dynamic_count);
  io(n.particle_vertex);
  io(n.vertex_particle);
  io(n.rest_positions);
  io(n.mass);
  io(n.inv_mass);
  io(n.structural);
  io(n.shear);
  io(n.bend);
  io(n.tethers);
  io(n.dihedral);
  io(n.triangles);
  io(n.cluster_begin);
  io(n.solver_parts);
}
template <class IO>
void proxy_fields(IO& io, GarmentAsset& a) {
  io(a.proxies);
  io(a.warnings);
}

// The cooked parts worth saving.
struct CookedFields {
  std::vector<std::uint32_t> xpbd_order, xpbd_runs;
  std::vector<std::uint8_t> xpbd_kinds;
  std::vector<std::uint32_t> xpbd_parts;
  std::vector<std::int32_t> fms_perm;
};
template <class IO>
void cooked_fields(IO& io, CookedFields& c) {
  io(c.xpbd_order);
  io(c.xpbd_runs);
  io(c.xpbd_kinds);
  io(c.xpbd_parts);
  io(c.fms_perm);
}

struct Section {
  std::uint32_t tag;
  void (*write)(Writer&, GarmentAsset&);
  void (*read)(Reader&, GarmentAsset&);
};
const Section kSections[] = {
    {make_tag("MESH"), &mesh_fields<Writer>, &mesh_fields<Reader>},
    {make_tag("SKEL"), &skeleton_fields<Writer>, &skeleton_fields<Reader>},
    {make_tag("REGN"), &region_fields<Writer>, &region_fields<Reader>},
    {make_tag("NETW"), &network_fields<Writer>, &network_fields<Reader>},
    {make_tag("PROX"), &proxy_fields<Writer>, &proxy_fields<Reader>},
};
constexpr std::uint32_t kCookedTag = make_tag("COOK");

// The saved XPBD order must be a permutation of the springs with runs that cover them; a run
// said to be independent must be (no shared particle): the wide kernel trusts it; and no particle
// written by one part may be touched by another, as threads project the parts at once.
bool use_saved_xpbd(const GarmentAsset& a, detail::SimulationAsset& cooked, const CookedFields& c) {
  const std::size_t n = cooked.springs.size();
  const std::vector<std::uint32_t>& runs = c.xpbd_runs;
  const std::vector<std::uint32_t>& parts = c.xpbd_parts;
  if (c.xpbd_order.size() != n || runs.empty() || runs.front() != 0 || runs.back() != n || c.xpbd_kinds.size() + 1 != runs.size())
    return false;
  for (std::size_t run = 0; run + 1 < runs.size(); ++run)
    if (runs[run] > runs[run + 1] || c.xpbd_kinds[run] > detail::kPinnedRun) return false;  // so every run lies within [0, n]
  if (parts.size() < 2 || parts.front() != 0 || parts.back() >= runs.size()) return false;
  for (std::size_t p = 0; p + 1 < parts.size(); ++p)
    if (parts[p] > parts[p + 1]) return false;
  std::vector<std::uint8_t> seen(n, 0);
  for (std::uint32_t i : c.xpbd_order)
    if (i >= n || seen[i]++) return false;
  const std::vector<Real>& inv_mass = a.network.inv_mass;
  // Per particle, the part that writes it and the last part that touched it.
  std::vector<std::uint32_t> stamp(a.network.particle_count(), ~0u), writer(a.network.particle_count(), ~0u), reader = writer;
  const auto other = [](std::uint32_t owner, std::size_t p) { return owner != ~0u && owner != p; };
  for (std::size_t p = 0; p + 1 < parts.size(); ++p)
    for (std::uint32_t run = parts[p]; run < parts[p + 1]; ++run)
      for (std::uint32_t k = runs[run]; k < runs[run + 1]; ++k) {
        const Spring& s = cooked.springs[c.xpbd_order[k]];
        for (std::uint32_t q : {s.a, s.b}) {
          const bool written = c.xpbd_kinds[run] != detail::kPinnedRun || inv_mass[q] != 0;
          if (other(writer[q], p) || (written && other(reader[q], p))) return false;
          reader[q] = static_cast<std::uint32_t>(p);
          if (written) writer[q] = static_cast<std::uint32_t>(p);
        }
      }
  detail::XpbdLayout layout;
  layout.order = c.xpbd_order;
  layout.run_begin = runs;
  layout.run_kind = c.xpbd_kinds;
  layout.part_run_begin = parts;
  layout.inv_mass.assign(inv_mass.begin(), inv_mass.end());
  for (std::size_t run = 0; run + 1 < runs.size(); ++run) {
    for (std::uint32_t k = runs[run]; k < runs[run + 1]; ++k) {
      const Spring& s = cooked.springs[c.xpbd_order[k]];
      layout.constraints.push_back({s.a, s.b, s.rest_length, 1 / s.stiffness});
      if (c.xpbd_kinds[run] != detail::kIndependentRun) continue;
      if (stamp[s.a] == run || stamp[s.b] == run) return false;
      stamp[s.a] = stamp[s.b] = static_cast<std::uint32_t>(run);
    }
  }
  detail::derive_xpbd_part_members(a.network, cooked.tethers_independent, layout);
  cooked.xpbd_part.set(std::move(layout));
  return true;
}

bool use_saved_fms(const GarmentAsset& a, detail::SimulationAsset& cooked, const CookedFields& c) {
  const std::size_t n = a.network.dynamic_count;
  if (c.fms_perm.size() != n) return false;
  std::vector<std::uint8_t> seen(n, 0);
  for (std::int32_t i : c.fms_perm)
    if (i < 0 || static_cast<std::size_t>(i) >= n || seen[static_cast<std::size_t>(i)]++) return false;
  cooked.saved_fast_mass_spring_permutation.assign(c.fms_perm.begin(), c.fms_perm.end());
  return true;
}

}  // namespace

Status save_asset(const GarmentAsset& asset, std::vector<std::uint8_t>& out) {
  if (Status s = validate_asset(asset); !s) return s;
  if (!asset.cooked) return make_error(ErrorCode::kInvalidArgument, "save_asset: the asset is not cooked (call cook_asset)");
  out.clear();
  ByteWriter w(out, kAssetMagic, kAssetVersion);
  Writer writer{w};
  GarmentAsset& a = const_cast<GarmentAsset&>(asset);  // the field lists only read through a Writer
  for (const Section& section : kSections) {
    w.begin_section(section.tag);
    section.write(writer, a);
    w.end_section();
  }
  // Every integrator's expensive parts, cooked now if no garment has needed them yet.
  const detail::XpbdLayout& xpbd = asset.cooked->xpbd(asset.network);
  const detail::LdltPattern& fms = asset.cooked->fast_mass_spring(asset.network);
  CookedFields c{xpbd.order, xpbd.run_begin, xpbd.run_kind, xpbd.part_run_begin, std::vector<std::int32_t>(fms.perm.begin(), fms.perm.end())};
  w.begin_section(kCookedTag);
  cooked_fields(writer, c);
  w.end_section();
  w.finish();
  return {};
}

Status save_asset(const GarmentAsset& asset, std::ostream& out) {
  std::vector<std::uint8_t> bytes;
  if (Status s = save_asset(asset, bytes); !s) return s;
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) return make_error(ErrorCode::kIoError, "save_asset: the stream refused the bytes");
  return {};
}

Result<std::shared_ptr<const GarmentAsset>> load_asset(Span<const std::uint8_t> data) {
  ByteReader r(data.data(), data.size());
  if (Status s = r.open(kAssetMagic, kAssetVersion, "garment asset"); !s) return s.error();
  auto asset = std::make_shared<GarmentAsset>();
  Reader reader{r};
  CookedFields cooked;
  bool has_cooked = false;
  std::size_t next = 0;  // sections in their order, each once, the cooked parts last
  std::uint32_t tag = 0;
  while (r.next_section(tag)) {
    if (next < std::size(kSections) && tag == kSections[next].tag) {
      kSections[next++].read(reader, *asset);
    } else if (next == std::size(kSections) && tag == kCookedTag && !has_cooked) {
      cooked_fields(reader, cooked);
      has_cooked = true;
    } else {
      r.fail();
    }
    if (!r.end_section()) break;
  }
  if (!r.ok() || next != std::size(kSections)) return make_error(ErrorCode::kParseError, "garment asset: corrupt or incomplete");
  if (Status s = validate_asset(*asset); !s) return make_error(ErrorCode::kParseError, "garment asset: " + s.message());
  std::shared_ptr<detail::SimulationAsset> cooked_asset = detail::cook_simulation_asset(*asset);
  if (has_cooked && (!use_saved_xpbd(*asset, *cooked_asset, cooked) || !use_saved_fms(*asset, *cooked_asset, cooked)))
    return make_error(ErrorCode::kParseError, "garment asset: its cooked parts do not match the asset (corrupt)");
  asset->cooked = std::move(cooked_asset);
  return std::shared_ptr<const GarmentAsset>(std::move(asset));
}

Result<std::shared_ptr<const GarmentAsset>> load_asset(std::istream& in) {
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return make_error(ErrorCode::kIoError, "load_asset: the stream failed");
  return load_asset(Span<const std::uint8_t>(bytes.data(), bytes.size()));
}

}  // namespace clothsim

// SPDX-License-Identifier: MIT
//
// Saved states (Garment::save_state / restore_state): the SimulationState in the container of
// serialize.h, tied to its asset by a fingerprint. Solver data is not saved: a solver keeps
// nothing between substeps that the state does not hold.
#include <algorithm>
#include <type_traits>

#include "serialize.h"
#include "simulation.h"

namespace clothsim::detail {

namespace {

constexpr std::uint32_t kStateMagic = make_tag("CLST");
constexpr std::uint32_t kStateVersion = 4;  // 2: the overstretched-step count; 3: the origin; 4: self-collision's touching flag
const std::uint32_t kSections[] = {make_tag("ASST"), make_tag("PART"), make_tag("TARG"),
                                   make_tag("PROX"), make_tag("CONT"), make_tag("CLCK")};
constexpr int kSectionCount = 6;

// What ties a state to its asset: the sizes, and a hash of the particles' rest positions.
std::uint64_t asset_fingerprint(const GarmentAsset& a) {
  std::vector<std::uint8_t> bytes;
  ByteWriter w(bytes, 0, 0);
  for (std::size_t n : {a.vertex_count(), a.network.particle_count(), std::size_t(a.network.dynamic_count), a.proxies.size(),
                        a.joint_count, a.network.spring_count()})
    w.u64(n);
  for (const Vec3& p : a.network.rest_positions)
    for (int c = 0; c < 3; ++c) w.f32(p[c]);
  return fnv1a(bytes.data(), bytes.size());
}

template <class V>
void write_vectors(ByteWriter& w, const std::vector<V>& values) {
  w.u32(static_cast<std::uint32_t>(values.size()));
  for (const V& v : values)
    for (int c = 0; c < 3; ++c) {
      if constexpr (std::is_same_v<typename V::Scalar, double>)
        w.f64(v[c]);
      else
        w.f32(v[c]);
    }
}

// Reads exactly `expected` vectors (another count is another asset, or a corrupt file).
template <class V>
bool read_vectors(ByteReader& r, std::size_t expected, std::vector<V>& values) {
  constexpr std::size_t bytes = 3 * sizeof(typename V::Scalar);
  if (r.count(bytes) != expected || !r.ok()) return false;
  values.resize(expected);
  for (V& v : values)
    for (int c = 0; c < 3; ++c) {
      if constexpr (std::is_same_v<typename V::Scalar, double>)
        v[c] = r.f64();
      else
        v[c] = r.f32();
    }
  return r.ok();
}

void write_transforms(ByteWriter& w, const std::vector<Transform>& values) {
  w.u32(static_cast<std::uint32_t>(values.size()));
  for (const Transform& t : values)
    for (int i = 0; i < 12; ++i) w.f32(t.matrix()(i % 3, i / 3));
}

bool read_transforms(ByteReader& r, std::size_t expected, std::vector<Transform>& out) {
  if (r.count(48) != expected || !r.ok()) return false;
  out.assign(expected, Transform::Identity());
  for (Transform& t : out)
    for (int i = 0; i < 12; ++i) t.matrix()(i % 3, i / 3) = r.f32();
  return r.ok();
}

}  // namespace

Status save_state(const Simulation& m, std::vector<std::uint8_t>& out) {
  const SimulationState& st = m.state;
  if (!st.initialized)
    return make_error(ErrorCode::kInvalidArgument, "save_state: the garment has not stepped or been reset yet: it has no state of its own");
  out.clear();
  ByteWriter w(out, kStateMagic, kStateVersion);
  w.begin_section(kSections[0]);
  w.u64(asset_fingerprint(*m.asset));
  w.end_section();
  w.begin_section(kSections[1]);
  write_vectors(w, st.x);
  write_vectors(w, st.v);
  w.end_section();
  w.begin_section(kSections[2]);
  write_vectors(w, st.skinned);
  write_vectors(w, st.skinned_prev);
  write_vectors(w, st.velocities);  // tight vertices' velocities need the last frame's dt
  w.end_section();
  w.begin_section(kSections[3]);
  write_transforms(w, st.proxy_world);
  write_transforms(w, st.world_proxies);
  w.end_section();
  w.begin_section(kSections[4]);
  write_vectors(w, st.contact_normals);
  w.end_section();
  w.begin_section(kSections[5]);
  w.f64(st.time);
  write_transforms(w, {st.world_prev});
  w.u8(st.initialized ? 1 : 0);
  w.u8(st.just_reset ? 1 : 0);
  w.u8(st.velocity_is_physical ? 1 : 0);
  w.u8(st.self_touching ? 1 : 0);
  w.u32(st.overstretched_steps);
  w.u32(st.overstretch_countdown);
  for (int i = 0; i < 3; ++i) w.f64(st.origin[i]);
  w.end_section();
  w.finish();
  return {};
}

Status restore_state(Simulation& m, Span<const std::uint8_t> data) {
  ByteReader r(data.data(), data.size());
  if (Status s = r.open(kStateMagic, kStateVersion, "garment state"); !s) return s;
  const GarmentAsset& a = *m.asset;
  const std::size_t nv = a.vertex_count(), np = a.network.particle_count(), nproxy = a.proxies.size();
  SimulationState in = m.state;  // filled section by section, committed at the end
  std::vector<Transform> world_prev;
  std::uint8_t flags[4] = {0, 0, 0, 0};
  // Each section exactly once, the asset's first.
  unsigned seen = 0;
  std::uint32_t tag = 0;
  while (r.next_section(tag)) {
    const int k = static_cast<int>(std::find(kSections, kSections + kSectionCount, tag) - kSections);
    if (k == kSectionCount || (seen >> k & 1u) || (k > 0 && !(seen & 1u))) break;
    bool ok = true;
    switch (k) {
      case 0:
        if (r.u64() != asset_fingerprint(a)) return make_error(ErrorCode::kInvalidArgument, "garment state: saved from another asset");
        break;
      case 1: ok = read_vectors(r, np, in.x) && read_vectors(r, np, in.v); break;
      case 2:
        ok = read_vectors(r, nv, in.skinned) && read_vectors(r, nv, in.skinned_prev) && read_vectors(r, nv, in.velocities);
        break;
      case 3: ok = read_transforms(r, nproxy, in.proxy_world) && read_transforms(r, nproxy, in.world_proxies); break;
      case 4: ok = read_vectors(r, m.state.contact_normals.size(), in.contact_normals); break;
      default:
        in.time = r.f64();
        ok = read_transforms(r, 1, world_prev);
        for (std::uint8_t& f : flags) f = r.u8();
        in.overstretched_steps = r.u32();
        in.overstretch_countdown = r.u32();
        for (int i = 0; i < 3; ++i) in.origin[i] = r.f64();
        ok = ok && all_finite_below(in.origin, kMaxMagnitude);
    }
    if (!ok || !r.end_section()) break;
    seen |= 1u << k;
  }
  if (!r.ok() || seen != (1u << kSectionCount) - 1) return make_error(ErrorCode::kParseError, "garment state: corrupt or incomplete");
  in.world_prev = world_prev[0];
  in.initialized = flags[0] != 0;
  in.just_reset = flags[1] != 0;
  in.velocity_is_physical = flags[2] != 0;
  in.self_touching = flags[3] != 0;
  const std::vector<Vec3> velocities = in.velocities;
  m.state = std::move(in);
  m.scratch.held.clear();
  forget_surface_motion(m);  // where the body and the inner layers were is not saved: their first frame back is not swept
  const StageInput input = m.input();
  write_output(input, {0, nv}, 0, m.state);
  m.state.velocities = velocities;
  all_normals(input, m.scratch, m.state);
  return {};
}

}  // namespace clothsim::detail

// SPDX-License-Identifier: MIT
//
// The collision stage of a Garment's step (internal): proxies are moved by updating transforms,
// a once-per-frame broadphase (FCL's dynamic AABB trees) pairs particle clusters with the proxies
// that can reach them, and each substep runs closed-form tests (FCL for boxes and hulls) with
// continuous collision against fast proxies, push-out, velocity correction and friction.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/garment.h"
#include "collision/edge_filter.h"
#include "collision/fcl_backend.h"
#include "detail/scalar.h"
#include "simulation_asset.h"
#include "simulation_state.h"

namespace clothsim::detail {

/// Transform between a and b: translation lerp, rotation slerp, uniform scale lerp.
Transform interpolate_transform(const Transform& a, const Transform& b, Real alpha);

/// Up to this many proxy–cluster pairs the broadphase tests each pair's boxes itself
/// (direct_overlapping_pairs); beyond, FCL's dynamic AABB trees are cheaper
/// (`clothsim-micro --benchmark_filter=BM_BroadphasePairs`).
constexpr std::size_t kDirectBroadphasePairs = 4096;

/// Every (cluster, proxy) whose boxes overlap, ordered by cluster then proxy (as
/// FclBackend::overlapping_pairs sorts them), into `pairs` (capacity reserved: no allocation).
void direct_overlapping_pairs(Span<const Aabb> proxy_boxes, Span<const Aabb> cluster_boxes,
                              std::vector<ClusterProxyPair>& pairs);

/// The collide stage's scratch and FCL objects; what persists between frames (the proxies' last
/// placement, the contacts) is in SimulationState.
class CollisionStage {
 public:
  Status init(const GarmentAsset& asset, const SimulationAsset& cooked);

  /// True when the stage has nothing to do (no proxies, or no dynamic particle).
  bool idle() const { return m_idle; }
  /// Readies FCL's narrowphase when these settings need it (boxes, hulls, the FCL-only path).
  Status configure(const GarmentSettings& settings);

  /// The proxies' shape → world transforms at the start of this frame, then at its end.
  void begin_frame(Span<const Transform> start);
  void end_frame(Span<const Transform> end);
  /// Moves the joint-bound proxies' start by `carry` (the share of world motion inertia scaling removes).
  void carry_start(const Transform& carry);

  /// Once per frame: which proxies can reach which cluster during `dt`.
  void broadphase(const SpringNetwork& net, const SVec3* x, const SVec3* v, Real dt, const GarmentSettings& settings,
                  std::uint32_t& warnings);

  /// Places the active proxies for the substep from frame fraction alpha0 to alpha1.
  void place_substep(Real alpha0, Real alpha1);

  /// Resolves contacts of the dynamic particles for one substep and writes each particle's
  /// contact normal (zero: none). A depth the solver held off this substep (`held`) counts as
  /// pressed in for friction: the normal force the hold took up.
  void collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, SReal h,
               const GarmentSettings& settings, const HeldContacts& held, Span<Vec3> contact_normals, StepStats& stats,
               std::uint32_t& warnings);

 private:
  void collide_edges(const SpringNetwork& net, SVec3* x, SVec3* v, Real inv_h, Real thickness, StepStats& stats);
  /// Sets up the wide filter's per-cluster and per-particle lists (init, with AVX2).
  void init_edge_filter(const SpringNetwork& net);
  /// The wide filter on cluster c's edges: its round candidates near the box of its edges
  /// (m_round_slots, m_round_axes), then the edges kept (m_kept_edges, m_kept_shapes; returns
  /// how many); clears the cluster's retests.
  std::size_t filter_cluster_edges(const SpringNetwork& net, std::size_t c, Real thickness);

  struct Sub {  // one proxy within the current substep
    PlacedShape start, end, local;
    Transform t_start, t_end, inv_start, inv_end;
    Real scale = 1;
    Real thin = 0;           // thinnest half-size: a particle moving less than this relative to the proxy cannot cross it
    Vec3 centre = Vec3::Zero();  // bounding sphere at the end of the substep
    Real radius = 0;
    Real motion = 0;         // bound on how far any point of the proxy moved during the substep
    bool unbounded = false;  // planes
    // For the edge pass, which tests every edge against every candidate: derived from `end` once
    // per substep (deriving them per test, or calling distance_to_capsule, measured 5–25 % slower).
    bool round = false;      // sphere or (tapered) capsule: the edge pass pushes springs out of it
    Real round_radius = 0;   // the larger end radius of a round shape
    Vec3 axis = Vec3::Zero();  // end.top - end.bottom, and 1 / its squared length (0 for a sphere)
    Real inv_axis2 = 0;
  };
  /// Squared distance from p to a round proxy's axis segment at the end of the substep.
  static Real axis_distance2(const Sub& s, const Vec3& p);
  bool contact_closed_form(std::size_t k, const Vec3& x0, const Vec3& x1, Real thickness, bool ccd, Vec3& target,
                           Vec3& normal) const;
  bool contact_fcl(std::size_t k, const Vec3& x0, const Vec3& x1, Real thickness, bool ccd, Vec3& target,
                   Vec3& normal, bool& failed);

  const std::vector<ColliderProxy>* m_proxies = nullptr;
  bool m_idle = true;
  std::vector<Transform> m_start, m_end;
  std::vector<Sub> m_sub;
  std::vector<Aabb> m_proxy_boxes, m_cluster_boxes;
  std::vector<ClusterProxyPair> m_pairs;
  std::vector<std::uint32_t> m_candidate_begin, m_candidates;
  const SimulationAsset* m_cooked = nullptr;  // cluster edges for the edge pass
  std::vector<std::uint8_t> m_active;
  // The edge pass's wide filter (AVX2): every particle in float, kept current through the pass's
  // own moves; each cluster's particles outside its range that its edges reach (its box is made
  // of both) and each particle's edges, ascending. Then for the cluster in hand: the round
  // candidates near its box (bit j of a kept edge: m_round_slots[j]), the edges the filter kept,
  // and the edges a contact moved after the filter read them (bit e: the cluster's edge e), which
  // test every candidate. m_edge_moves: per cluster, the edges the last pass pushed out.
  bool m_wide_edges = false;
  std::vector<FloatPoint> m_points;
  std::vector<std::uint32_t> m_outer_begin, m_outer;
  std::vector<std::uint32_t> m_particle_edge_begin, m_particle_edges;
  std::vector<RoundAxis> m_round_axes;
  std::vector<std::uint32_t> m_round_slots;
  std::vector<std::uint32_t> m_kept_edges;
  std::vector<std::uint64_t> m_kept_shapes;
  std::vector<std::uint64_t> m_retest;
  std::vector<std::uint32_t> m_edge_moves;
  std::vector<std::uint32_t> m_planes;
  FclBackend m_fcl;
};

}  // namespace clothsim::detail

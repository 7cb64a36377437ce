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
#include "collision/fcl_backend.h"
#include "detail/scalar.h"
#include "simulation_asset.h"
#include "simulation_state.h"

namespace clothsim::detail {

/// Transform between a and b: translation lerp, rotation slerp, uniform scale lerp.
Transform interpolate_transform(const Transform& a, const Transform& b, Real alpha);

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
  bool contact_closed_form(std::size_t k, const Vec3& x0, const Vec3& x1, Real thickness, bool ccd, Vec3& target,
                           Vec3& normal) const;
  /// Sets particle p's bit for round proxy k when an edge of p's could touch it from x (d2: squared distance to its centre).
  void note_near(std::uint32_t p, std::uint32_t k, const Vec3& x, Real d2, Real thickness);
  /// Whether an edge (owner: its particle in the cluster; other in the same cluster or not) may
  /// skip the proxies missing from its particles' masks: it is no longer than their reach allows
  /// and they have not moved past it since.
  bool edge_masks_hold(std::uint32_t owner, std::uint32_t other, bool same_cluster, Real length2, Real thickness) const;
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
  // The edge pass tests an edge against the round proxies its particles came near in this
  // substep's particle pass (bit k: proxy k; at most 64 proxies), not against every candidate:
  // the distance to a shape changes by at most a point's move, so an edge of length L touches a
  // shape only if one end is within L / 2 of it. m_moved bounds each particle's move since.
  bool m_edge_masks = false;
  bool m_masks_used = false;  // by some cluster in this substep: the edge pass keeps m_moved
  std::vector<std::uint64_t> m_near;
  std::vector<std::uint64_t> m_round;  // per cluster, its round candidates (the broadphase's)
  std::vector<Real> m_moved;
  std::vector<std::uint32_t> m_planes;
  FclBackend m_fcl;
};

}  // namespace clothsim::detail

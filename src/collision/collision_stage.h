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
#include "solvers/solver.h"

namespace clothsim::detail {

/// Transform between a and b: translation lerp, rotation slerp, uniform scale lerp.
Transform interpolate_transform(const Transform& a, const Transform& b, Real alpha);

class CollisionStage {
 public:
  Status init(const GarmentAsset& asset);

  /// True when the stage has nothing to do (no proxies, or no dynamic particle).
  bool idle() const { return m_idle; }

  /// Sets the proxies' shape → world transforms at the end of the frame; the start is the last end.
  void set_frame_end(Span<const Transform> proxy_to_world);
  /// Forgets the motion: start = end (reset, teleport).
  void collapse_motion();
  /// Moves the joint-bound proxies' start by `carry` (the share of world motion inertia scaling removes).
  void carry_start(const Transform& carry);

  /// Once per frame: which proxies can reach which cluster during `dt`.
  void broadphase(const SpringNetwork& net, const SVec3* x, const SVec3* v, Real dt, const GarmentSettings& settings,
                  std::uint32_t& warnings);

  /// Places the active proxies for the substep from frame fraction alpha0 to alpha1.
  void place_substep(Real alpha0, Real alpha1);

  /// Resolves contacts of the dynamic particles for one substep.
  void collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, SReal h,
               const GarmentSettings& settings, StepStats& stats, std::uint32_t& warnings);

  /// What the next frame depends on: the proxies' placement at the end of the last frame and the
  /// contacts of the last substep (saved states).
  Span<const Transform> end_transforms() const { return m_end; }
  Span<const Vec3> contacts() const { return m_contact_normals; }
  /// Restores both (sizes checked by the caller); the held depths are the solver's, cleared.
  void restore(Span<const Transform> end, Span<const Vec3> contact_normals);
  /// Per dynamic particle, the normal of its last contact in the last collide() (zero: none).
  const Vec3* contact_normals() const { return m_contact_normals.data(); }
  /// Per dynamic particle, how far the solver held it out of its contact in this substep (m);
  /// collide() counts it as pressed in for friction (the normal force the hold took up). The
  /// solver that writes it clears its own entries of the substep before, so an integrator that
  /// holds nothing costs nothing here.
  Real* held_depth() { return m_held_depth.data(); }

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
    Vec3 axis = Vec3::Zero();  // end.b - end.a, and 1 / its squared length (0 for a sphere)
    Real inv_axis2 = 0;
  };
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
  std::vector<Edge> m_cluster_edges;  // structural and shear springs, grouped by their owner's cluster
  std::vector<std::uint32_t> m_cluster_edge_begin;
  std::vector<Vec3> m_contact_normals;
  std::vector<Real> m_held_depth;
  std::vector<std::uint8_t> m_active;
  std::vector<std::uint32_t> m_planes;
  FclBackend m_fcl;
};

}  // namespace clothsim::detail

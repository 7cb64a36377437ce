// SPDX-License-Identifier: MIT
//
// Bind time: build_garment / build_cloth / build_strands make an immutable GarmentAsset, cooked
// for simulation and shareable by any number of Garments (garment.h).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/colliders.h"
#include "clothsim/mesh.h"
#include "clothsim/regions.h"
#include "clothsim/result.h"
#include "clothsim/skin_transfer.h"
#include "clothsim/spring_network.h"

namespace clothsim {

namespace detail {
struct SimulationAsset;
}  // namespace detail

/// How build_garment keeps fitted proxies clear of the garment it dresses.
struct ProxyTrimSettings {
  /// Fitted proxies are shrunk until every loose garment particle starts at least this far (m)
  /// outside them in the bind pose; a proxy that would lose most of its radius is dropped.
  Real clearance = Real(0.01);
  /// Fitted proxies farther than this (m) from every loose particle in the bind pose are dropped
  /// (a T-posed hand is no collider for a skirt). Infinity keeps them all; 0 = 6 % of the body's
  /// size (its bind-pose extent: 0.1 m on a 1.75 m body).
  Real reach = 0;
};

struct BuildSettings {
  RegionSettings regions;
  SkinTransferSettings transfer;
  SpringNetworkSettings springs;
  ProxyFitSettings proxy_fit;
  ProxyTrimSettings proxy_trim;
  /// Hand-made proxies (bound to joints of the body, or in the world with joint = kWorldJoint).
  std::vector<ColliderProxy> proxies;
  /// Triangles with an area below this (m²) or repeated indices are dropped (with a warning).
  Real min_triangle_area = Real(1e-12);
};

/// A pin for build_cloth: fixes a vertex in the world, or to joint `joint` of the pose.
struct Pin {
  std::uint32_t vertex = 0;
  std::int32_t joint = kWorldJoint;
};

/// Everything bind time computes; immutable once built and shared between instances.
struct GarmentAsset {
  TriangleMesh mesh;                     ///< Rest (bind-pose) garment, degenerate triangles removed.
  std::size_t joint_count = 0;           ///< A Pose for this asset has this many joints.
  std::vector<Transform> inverse_bind;   ///< Per joint (identity frames for build_cloth).
  /// Per joint, its parent or -1 (the body skeleton's; all -1 for build_cloth joints).
  std::vector<std::int32_t> joint_parents;
  /// Per garment vertex. A vertex fixed in the world (a world pin) is bound to the extra slot
  /// `joint_count`, which skinning keeps at the identity: the one place where the world is not
  /// kWorldJoint, because weights index joints as 16-bit unsigned numbers.
  std::vector<SkinWeights> skin;
  std::vector<Vec3> bind_body_normals;   ///< Per vertex: body normal at its bound point (backstop direction).
  RegionMap regions;
  SpringNetwork network;
  std::vector<ColliderProxy> proxies;
  std::vector<std::string> warnings;
  /// What the per-frame side derives from the rest once, shared by every Garment of the asset
  /// (build_* and load_asset cook it; after editing an asset, call cook_asset).
  std::shared_ptr<const detail::SimulationAsset> cooked;

  std::size_t vertex_count() const { return mesh.positions.size(); }
};

/// Checks every array and index of an asset (sizes, ranges, finiteness): what cook_asset and
/// load_asset run before they trust one.
Status validate_asset(const GarmentAsset& asset);

/// (Re)cooks `asset.cooked` from the rest of the asset, after validate_asset: call it after
/// editing an asset that build_* or load_asset made (Garment::create refuses an asset whose
/// sizes no longer match its cooked part).
Status cook_asset(GarmentAsset& asset);

/// Writes an asset with its cooked parts (every integrator's, cooked now if need be) as a
/// versioned binary of tagged sections with a checksum, every number little-endian. Loading it
/// needs neither the body nor assimp.
Status save_asset(const GarmentAsset& asset, std::vector<std::uint8_t>& out);
Status save_asset(const GarmentAsset& asset, std::ostream& out);
/// Reads a saved asset back, cooked. Errors tell a file written by another format version ("re-
/// cook it from its sources": old versions are not migrated) from a corrupt or truncated one. A
/// hostile file gives an error, never a crash, and allocates at most about 4× its own size.
Result<std::shared_ptr<const GarmentAsset>> load_asset(Span<const std::uint8_t> data);
Result<std::shared_ptr<const GarmentAsset>> load_asset(std::istream& in);

/// Dresses a garment on a body. The garment must be in the body's bind pose and frame.
Result<std::shared_ptr<const GarmentAsset>> build_garment(const Body& body, const TriangleMesh& garment,
                                                          const BuildSettings& settings = {});

/// A cloth without a body: every vertex is simulated except the pins. A pin on joint j follows
/// pose.world × pose.joints[j] × its rest position; the asset expects poses with (largest pin
/// joint + 1) joints (none when every pin is a world pin).
Result<std::shared_ptr<const GarmentAsset>> build_cloth(const TriangleMesh& mesh, const std::vector<Pin>& pins,
                                                        const BuildSettings& settings = {});

/// Strands without triangles (ropes, chains, hair): one structural spring per edge, pins as in
/// build_cloth. Needs settings.springs.total_mass > 0 (spread evenly over the free vertices).
/// With no edges at all, every vertex is a free particle.
Result<std::shared_ptr<const GarmentAsset>> build_strands(const std::vector<Vec3>& positions, const std::vector<Edge>& edges,
                                                          const std::vector<Pin>& pins, const BuildSettings& settings);

}  // namespace clothsim

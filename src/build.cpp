// SPDX-License-Identifier: MIT
//
// Bind time: build_garment (regions, skin transfer, spring network, proxies) and build_cloth.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <unordered_map>

#include "clothsim/garment.h"
#include "detail/union_find.h"

namespace clothsim {

namespace {

Status validate_proxies(const std::vector<ColliderProxy>& proxies, std::size_t joint_count) {
  for (std::size_t i = 0; i < proxies.size(); ++i) {
    const ColliderProxy& p = proxies[i];
    if (Status s = validate_shape(p.shape); !s)
      return make_error(ErrorCode::kInvalidArgument, "proxy " + std::to_string(i) + " ('" + p.name + "'): " + s.message());
    if (p.joint < kWorldJoint || (p.joint >= 0 && static_cast<std::size_t>(p.joint) >= joint_count))
      return make_error(ErrorCode::kInvalidArgument, "proxy " + std::to_string(i) + " ('" + p.name + "') is bound to joint " +
                                                         std::to_string(p.joint) + " of " + std::to_string(joint_count));
    if (!p.local.matrix().allFinite())
      return make_error(ErrorCode::kInvalidArgument, "proxy " + std::to_string(i) + " has a non-finite transform");
  }
  return {};
}

// Copies the mesh, drops degenerate triangles and reports them.
Result<TriangleMesh> prepare_mesh(const TriangleMesh& mesh, Real min_triangle_area, std::vector<std::string>& warnings) {
  if (Status s = validate_mesh(mesh); !s) return make_error(s.error().code, "garment: " + s.message());
  if (!(min_triangle_area >= 0)) return make_error(ErrorCode::kInvalidArgument, "min_triangle_area must be >= 0");
  TriangleMesh out = mesh;
  const std::size_t dropped = drop_degenerate_triangles(out, min_triangle_area);
  if (dropped > 0) warnings.push_back("dropped " + std::to_string(dropped) + " degenerate triangles (zero area or repeated indices)");
  if (out.triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "garment has no non-degenerate triangle");
  return out;
}

// Fitted proxies are robust percentiles of the skin, so they bulge past it where cross-sections
// are not round; a garment close to the body there would start inside them. Shrink each fitted
// proxy until the loose particles clear it by `clearance` at bind time.
void trim_fitted_proxies(const Body& body, const SpringNetwork& net, const ProxyTrimSettings& trim,
                         std::vector<ColliderProxy>& proxies, std::vector<std::string>& warnings) {
  const Skeleton& skeleton = body.skeleton;
  const Real reach = trim.reach > 0 ? trim.reach : Real(0.06) * compute_bounds(body.skin.mesh.positions).extent().maxCoeff();
  std::size_t dropped = 0, trimmed = 0;
  std::vector<ColliderProxy> kept;
  for (ColliderProxy& proxy : proxies) {
    if (!proxy.fitted || !proxy.shape.closed_form() || proxy.shape.type == ShapeType::kPlane) {
      kept.push_back(std::move(proxy));
      continue;
    }
    const Transform placement = skeleton.inverse_bind[static_cast<std::size_t>(proxy.joint)].inverse() * proxy.local;
    const PlacedShape placed = place_shape(proxy.shape, placement);
    Real nearest = std::numeric_limits<Real>::infinity();
    for (std::uint32_t p = 0; p < net.dynamic_count; ++p)
      nearest = std::min(nearest, distance_to(placed, net.rest_positions[p]).distance);
    if (nearest > reach) continue;  // out of the garment's reach: not a finding worth a warning
    if (nearest >= trim.clearance) {
      kept.push_back(std::move(proxy));
      continue;
    }
    const Real cut = trim.clearance - nearest;
    ColliderShape& shape = proxy.shape;
    if (shape.radius - cut < Real(0.25) * shape.radius || shape.radius_top - cut < Real(0.25) * shape.radius_top) {
      ++dropped;
      continue;
    }
    shape.radius -= cut;
    shape.radius_top -= cut;
    ++trimmed;
    kept.push_back(std::move(proxy));
  }
  proxies.swap(kept);
  if (trimmed + dropped > 0)
    warnings.push_back("fitted proxies kept clear of the garment: " + std::to_string(trimmed) + " trimmed, " +
                       std::to_string(dropped) + " dropped");
}

// Each connected loose region (through its triangles) blends from its nearest control point's
// weights at the boundary (targets stay continuous there) to the mean weights of all its control
// points over `blend` metres of geodesic distance (the far cloth moves as one piece). A backstop
// is kept only where the vertex still moves with the body part beneath it.
void average_loose_weights(GarmentAsset& asset, Real blend) {
  const std::size_t n = asset.vertex_count();
  const RegionMap& r = asset.regions;
  detail::UnionFind pieces(n);  // the loose regions, through their triangles
  for (std::size_t t = 0; t < asset.mesh.triangles.size(); ++t)
    if (!r.triangle_tight[t]) pieces.join(asset.mesh.triangles[t]);
  std::unordered_map<std::uint32_t, std::map<std::uint16_t, double>> sums;
  std::unordered_map<std::uint32_t, double> counts;
  for (std::uint32_t v = 0; v < n; ++v) {
    if (r.vertex_class[v] != VertexClass::kControl) continue;
    const std::uint32_t c = pieces.root(v);
    for (std::size_t k = 0; k < kMaxInfluences; ++k)
      if (asset.skin[v].weights[k] > 0) sums[c][asset.skin[v].joints[k]] += asset.skin[v].weights[k];
    counts[c] += 1;
  }
  std::unordered_map<std::uint32_t, SkinWeights> mean;
  for (const auto& [c, joints] : sums) {
    std::vector<std::uint16_t> ids;
    std::vector<Real> ws;
    for (const auto& [j, w] : joints) {
      ids.push_back(j);
      ws.push_back(static_cast<Real>(w / counts[c]));
    }
    mean[c] = make_skin_weights(ids.data(), ws.data(), ids.size());
  }
  const std::vector<SkinWeights> surface = asset.skin;
  for (std::uint32_t v = 0; v < n; ++v) {
    if (r.vertex_class[v] != VertexClass::kLoose) continue;
    const auto it = mean.find(pieces.root(v));
    if (it == mean.end() || r.nearest_control[v] < 0) continue;
    const Real s = blend > 0 ? std::min(Real(1), r.control_distance[v] / blend) : Real(1);
    const Real f = s * s * (3 - 2 * s);  // smoothstep
    const SkinWeights& near = surface[static_cast<std::size_t>(r.nearest_control[v])];
    std::uint16_t ids[2 * kMaxInfluences];
    Real ws[2 * kMaxInfluences];
    for (std::size_t k = 0; k < kMaxInfluences; ++k) {
      ids[k] = near.joints[k];
      ws[k] = (1 - f) * near.weights[k];
      ids[kMaxInfluences + k] = it->second.joints[k];
      ws[kMaxInfluences + k] = f * it->second.weights[k];
    }
    asset.skin[v] = make_skin_weights(ids, ws, 2 * kMaxInfluences, it->second.joints[0]);
    if (surface[v].joints[0] != asset.skin[v].joints[0]) asset.regions.backstop[v] = Backstop{};
  }
}

// Loose vertices that no control point reaches hang on nothing: worth a word to the user.
void warn_unattached(const GarmentAsset& asset, std::vector<std::string>& warnings) {
  std::size_t free_count = 0;
  for (std::size_t v = 0; v < asset.regions.vertex_class.size(); ++v)
    if (asset.regions.vertex_class[v] == VertexClass::kLoose && std::isinf(asset.regions.control_distance[v]))
      ++free_count;
  if (free_count > 0)
    warnings.push_back(std::to_string(free_count) + " loose vertices are reached by no control point; they fall freely");
}

}  // namespace

Result<std::shared_ptr<const GarmentAsset>> build_garment(const Body& body, const TriangleMesh& garment,
                                                          const BuildSettings& settings) {
  if (Status s = validate_skeleton(body.skeleton); !s) return make_error(s.error().code, "body skeleton: " + s.message());
  if (Status s = validate_skinned_mesh(body.skin, body.skeleton.joint_count()); !s)
    return make_error(s.error().code, "body skin: " + s.message());
  if (!(settings.proxy_trim.reach >= 0) || !(settings.proxy_trim.clearance >= 0))
    return make_error(ErrorCode::kInvalidArgument, "proxy_trim reach and clearance must be >= 0 (reach 0: 6 % of the body's size)");
  auto asset = std::make_shared<GarmentAsset>();
  Result<TriangleMesh> mesh = prepare_mesh(garment, settings.min_triangle_area, asset->warnings);
  if (!mesh) return mesh.error();
  asset->mesh = std::move(mesh.value());
  const TriangleMesh& g = asset->mesh;
  const std::size_t n = g.positions.size();

  const BodySurface surface(body);
  Result<RegionMap> regions = classify_regions(surface, g, settings.regions);
  if (!regions) return make_error(regions.error().code, "regions: " + regions.message());
  asset->regions = std::move(regions.value());

  Result<SkinTransfer> transfer = transfer_skin_weights(surface, g, settings.transfer,
                                                        settings.transfer.mode == TransferMode::kClosestPoint
                                                            ? &asset->regions.body_point
                                                            : nullptr);
  if (!transfer) return make_error(transfer.error().code, "skin transfer: " + transfer.message());
  asset->skin = std::move(transfer.value().weights);
  // Loose regions hang from the tight one: their skinned (target) positions move with the average
  // skinning of the control points they hang from, as one piece. Copying the body under each
  // vertex instead tears a skirt's targets apart between the thighs, and copying the nearest
  // control point makes neighbouring columns follow different legs.
  if (settings.transfer.loose_from_control_points) average_loose_weights(*asset, settings.transfer.loose_blend_distance);
  asset->joint_count = body.skeleton.joint_count();
  asset->inverse_bind = body.skeleton.inverse_bind;

  // Body normal at each garment vertex's closest point: the backstop direction.
  std::vector<Vec3> body_normals;
  compute_vertex_normals(body.skin.mesh.positions, body.skin.mesh.triangles, body_normals);
  asset->bind_body_normals.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    const ClosestPoint& cp = asset->regions.body_point[v];
    const Triangle& tri = surface.index().triangles()[cp.triangle];
    const Vec3 nn = interpolate(body_normals, tri, cp.barycentric);
    asset->bind_body_normals[v] = nn.norm() > Real(1e-12) ? Vec3(nn.normalized()) : Vec3::UnitY();
  }

  std::vector<std::uint8_t> loose(g.triangles.size()), kinematic(n);
  for (std::size_t t = 0; t < g.triangles.size(); ++t) loose[t] = asset->regions.triangle_tight[t] ? 0 : 1;
  for (std::size_t v = 0; v < n; ++v) kinematic[v] = asset->regions.vertex_class[v] == VertexClass::kControl ? 1 : 0;
  Result<SpringNetwork> network = build_spring_network(g, loose, kinematic, settings.springs);
  if (!network) return make_error(network.error().code, "springs: " + network.message());
  asset->network = std::move(network.value());

  if (Status s = validate_proxies(settings.proxies, asset->joint_count); !s) return s.error();
  Result<std::vector<ColliderProxy>> fitted = fit_proxies(body, settings.proxy_fit);
  if (fitted) {
    asset->proxies = std::move(fitted.value());
    trim_fitted_proxies(body, asset->network, settings.proxy_trim, asset->proxies, asset->warnings);
  } else {
    asset->warnings.push_back("proxy fitting: " + fitted.message());
  }
  asset->proxies.insert(asset->proxies.end(), settings.proxies.begin(), settings.proxies.end());
  warn_unattached(*asset, asset->warnings);
  asset->joint_parents = body.skeleton.parents;
  if (Status s = cook_asset(*asset); !s) return s.error();
  return std::shared_ptr<const GarmentAsset>(std::move(asset));
}

namespace {

// build_cloth and build_strands: every vertex simulated except the pins. Pins follow their
// frame; free vertices are skinned rigidly to their nearest pin's frame, so that reset() puts
// the cloth where its pins are. `make_network` builds the springs once the pins are known.
template <class MakeNetwork>
Result<std::shared_ptr<const GarmentAsset>> build_pinned(std::shared_ptr<GarmentAsset> asset, const std::vector<Pin>& pins,
                                                         const BuildSettings& settings, MakeNetwork make_network) {
  const TriangleMesh& g = asset->mesh;
  const std::size_t n = g.positions.size();
  std::int32_t frames = 0;
  std::vector<std::int32_t> pin_frame(n, -2);  // -2: not pinned
  for (std::size_t i = 0; i < pins.size(); ++i) {
    const Pin& p = pins[i];
    if (p.vertex >= n)
      return make_error(ErrorCode::kInvalidArgument, "pin " + std::to_string(i) + " names vertex " + std::to_string(p.vertex) +
                                                         " of " + std::to_string(n));
    if (p.joint < kWorldJoint || p.joint > 65534)
      return make_error(ErrorCode::kInvalidArgument, "pin " + std::to_string(i) + " has an invalid joint " + std::to_string(p.joint));
    pin_frame[p.vertex] = p.joint;
    frames = std::max(frames, p.joint + 1);
  }
  for (const ColliderProxy& p : settings.proxies) frames = std::max(frames, p.joint + 1);
  asset->joint_count = static_cast<std::size_t>(frames);
  asset->inverse_bind.assign(asset->joint_count, Transform::Identity());
  const auto world_joint = static_cast<std::uint16_t>(asset->joint_count);  // the identity slot

  asset->skin.resize(n);
  std::vector<std::uint32_t> pinned;
  for (std::size_t v = 0; v < n; ++v)
    if (pin_frame[v] != -2) pinned.push_back(static_cast<std::uint32_t>(v));
  for (std::size_t v = 0; v < n; ++v) {
    std::int32_t frame = pin_frame[v];
    if (frame == -2) {
      Real best = std::numeric_limits<Real>::infinity();
      frame = kWorldJoint;
      for (std::uint32_t q : pinned) {
        const Real d = (g.positions[q] - g.positions[v]).squaredNorm();
        if (d < best) {
          best = d;
          frame = pin_frame[q];
        }
      }
    }
    asset->skin[v] = SkinWeights::rigid(frame == kWorldJoint ? world_joint : static_cast<std::uint16_t>(frame));
  }
  asset->bind_body_normals.assign(n, Vec3::UnitY());

  RegionMap& r = asset->regions;
  r.vertex_class.resize(n);
  std::vector<std::uint8_t> kinematic(n);
  for (std::size_t v = 0; v < n; ++v) {
    kinematic[v] = pin_frame[v] != -2 ? 1 : 0;
    r.vertex_class[v] = kinematic[v] ? VertexClass::kControl : VertexClass::kLoose;
  }
  r.sleeve_joint.assign(n, -1);
  r.triangle_tight.assign(g.triangles.size(), 0);
  r.body_distance.assign(n, 0);
  r.body_point.assign(n, ClosestPoint{});
  r.control_distance.assign(n, std::numeric_limits<Real>::infinity());
  r.nearest_control.assign(n, -1);
  r.max_distance.assign(n, std::numeric_limits<Real>::infinity());
  for (std::size_t v = 0; v < n; ++v)
    if (kinematic[v]) r.max_distance[v] = 0;
  r.backstop.assign(n, Backstop{});

  Result<SpringNetwork> network = make_network(kinematic);
  if (!network) return make_error(network.error().code, "springs: " + network.message());
  asset->network = std::move(network.value());
  if (Status s = validate_proxies(settings.proxies, asset->joint_count); !s) return s.error();
  asset->proxies = settings.proxies;
  asset->joint_parents.assign(asset->joint_count, -1);
  if (Status s = cook_asset(*asset); !s) return s.error();
  return std::shared_ptr<const GarmentAsset>(std::move(asset));
}

}  // namespace

Result<std::shared_ptr<const GarmentAsset>> build_cloth(const TriangleMesh& cloth, const std::vector<Pin>& pins,
                                                        const BuildSettings& settings) {
  auto asset = std::make_shared<GarmentAsset>();
  Result<TriangleMesh> mesh = prepare_mesh(cloth, settings.min_triangle_area, asset->warnings);
  if (!mesh) return mesh.error();
  asset->mesh = std::move(mesh.value());
  const GarmentAsset* a = asset.get();
  return build_pinned(std::move(asset), pins, settings, [&](const std::vector<std::uint8_t>& kinematic) {
    return build_spring_network(a->mesh, {}, kinematic, settings.springs);
  });
}

Result<std::shared_ptr<const GarmentAsset>> build_strands(const std::vector<Vec3>& positions, const std::vector<Edge>& edges,
                                                          const std::vector<Pin>& pins, const BuildSettings& settings) {
  if (positions.empty()) return make_error(ErrorCode::kInvalidArgument, "strands: no vertices");
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (!positions[i].allFinite())
      return make_error(ErrorCode::kInvalidArgument, "strands: vertex " + std::to_string(i) + " has a non-finite coordinate");
  auto asset = std::make_shared<GarmentAsset>();
  asset->mesh.positions = positions;
  const GarmentAsset* a = asset.get();
  return build_pinned(std::move(asset), pins, settings, [&](const std::vector<std::uint8_t>& kinematic) {
    return build_spring_network_from_edges(a->mesh.positions, edges, kinematic, settings.springs);
  });
}

}  // namespace clothsim

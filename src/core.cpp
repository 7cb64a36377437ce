// SPDX-License-Identifier: MIT
//
// Assert handler, version, and the small core types (skeleton, pose, skinned mesh, body).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "clothsim/assert.h"
#include "clothsim/body.h"
#include "clothsim/config.h"
#include "clothsim/pose.h"
#include "clothsim/profiler.h"
#include "clothsim/result.h"
#include "clothsim/skeleton.h"
#include "clothsim/skinned_mesh.h"

namespace clothsim {

// --- assert ----------------------------------------------------------------------------------

namespace {
void default_assert_handler(const char*, const char*, const char*, int) { std::abort(); }
std::atomic<AssertHandler> g_assert_handler{&default_assert_handler};
}  // namespace

namespace {
ProfilerHooks g_profiler_hooks;
}  // namespace

ProfilerHooks set_profiler_hooks(const ProfilerHooks& hooks) {
  CLOTHSIM_ASSERT((hooks.begin_zone == nullptr) == (hooks.end_zone == nullptr), "set_profiler_hooks: set both hooks or neither");
  const ProfilerHooks previous = g_profiler_hooks;
  g_profiler_hooks = hooks.begin_zone != nullptr && hooks.end_zone != nullptr ? hooks : ProfilerHooks{};
  return previous;
}
const ProfilerHooks& profiler_hooks() { return g_profiler_hooks; }

AssertHandler set_assert_handler(AssertHandler handler) {
  return g_assert_handler.exchange(handler != nullptr ? handler : &default_assert_handler);
}

namespace detail {
void assert_failed(const char* expression, const char* message, const char* file, int line) {
  g_assert_handler.load()(expression, message, file, line);
  // A handler that returns did not stop the program; contracts must not continue silently.
  std::abort();
}
void value_of_error(const Error& error) {
  const std::string message = "Result::value() on an error: " + error.message;
  std::fprintf(stderr, "clothsim: %s\n", message.c_str());
  assert_failed("ok()", message.c_str(), __FILE__, __LINE__);
  std::abort();
}

void error_of_value() {
  std::fprintf(stderr, "clothsim: Result::error() on a value\n");
  assert_failed("!ok()", "Result::error() on a value", __FILE__, __LINE__);
  std::abort();
}
}  // namespace detail

#define CLOTHSIM_STR2(x) #x
#define CLOTHSIM_STR(x) CLOTHSIM_STR2(x)
const char* version_string() {
  return CLOTHSIM_STR(CLOTHSIM_VERSION_MAJOR) "." CLOTHSIM_STR(CLOTHSIM_VERSION_MINOR) "." CLOTHSIM_STR(
      CLOTHSIM_VERSION_PATCH);
}

// --- transforms ------------------------------------------------------------------------------

namespace {
// The linear part with each column divided by its length (a zero column is left as it is).
Mat3 unscaled(const Transform& t, Vec3* scale) {
  Mat3 r = t.linear();
  for (int c = 0; c < 3; ++c) {
    const Real n = r.col(c).norm();
    if (scale != nullptr) (*scale)[c] = n;
    if (n > Real(1e-20)) r.col(c) /= n;
  }
  return r;
}
}  // namespace

Quat rotation_of(const Transform& t) { return Quat(unscaled(t, nullptr)).normalized(); }

JointTransform decompose(const Transform& t) {
  JointTransform out;
  out.translation = t.translation();
  Mat3 r = unscaled(t, &out.scale);
  if (r.determinant() < 0) {  // a mirror: fold it into one negative scale
    out.scale.x() = -out.scale.x();
    r.col(0) = -r.col(0);
  }
  out.rotation = Quat(r).normalized();
  return out;
}

// --- skeleton --------------------------------------------------------------------------------

std::int32_t Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<std::int32_t>(i);
  return -1;
}

std::int32_t Skeleton::add_joint(std::string name, std::int32_t parent, const JointTransform& local,
                                 const Transform& inv_bind) {
  CLOTHSIM_ASSERT(parent < static_cast<std::int32_t>(names.size()), "parent must precede its child");
  names.push_back(std::move(name));
  parents.push_back(parent);
  rest_local.push_back(local);
  inverse_bind.push_back(inv_bind);
  return static_cast<std::int32_t>(names.size() - 1);
}

Status validate_skeleton(const Skeleton& s) {
  const std::size_t n = s.names.size();
  if (n == 0) return make_error(ErrorCode::kInvalidArgument, "skeleton has no joints");
  if (n > 65535) return make_error(ErrorCode::kInvalidArgument, "skeleton has more than 65535 joints");
  if (s.parents.size() != n || s.inverse_bind.size() != n || s.rest_local.size() != n)
    return make_error(ErrorCode::kInvalidArgument,
                      "skeleton arrays differ in size (names " + std::to_string(n) + ", parents " +
                          std::to_string(s.parents.size()) + ", inverse_bind " +
                          std::to_string(s.inverse_bind.size()) + ", rest_local " +
                          std::to_string(s.rest_local.size()) + ")");
  for (std::size_t j = 0; j < n; ++j) {
    if (s.parents[j] < -1 || s.parents[j] >= static_cast<std::int32_t>(j))
      return make_error(ErrorCode::kInvalidArgument, "joint " + std::to_string(j) + " ('" + s.names[j] +
                                                         "') has parent " + std::to_string(s.parents[j]) +
                                                         "; parents must come before their children");
    const JointTransform& r = s.rest_local[j];
    if (!r.translation.allFinite() || !r.rotation.coeffs().allFinite() || !r.scale.allFinite())
      return make_error(ErrorCode::kInvalidArgument, "joint " + std::to_string(j) + " has a non-finite rest transform");
    if (!s.inverse_bind[j].matrix().allFinite())
      return make_error(ErrorCode::kInvalidArgument, "joint " + std::to_string(j) + " has a non-finite inverse bind matrix");
    if (std::abs(s.inverse_bind[j].linear().determinant()) < Real(1e-12))
      return make_error(ErrorCode::kInvalidArgument, "joint " + std::to_string(j) + " has a singular inverse bind matrix");
  }
  return {};
}

void local_to_model(const Skeleton& s, Span<const JointTransform> local, Span<Transform> model) {
  CLOTHSIM_ASSERT(local.size() == s.joint_count(), "size mismatch");
  local_to_model(s.parents, local, model);
}

void local_to_model(Span<const std::int32_t> parents, Span<const JointTransform> local, Span<Transform> model) {
  CLOTHSIM_ASSERT(local.size() == parents.size() && model.size() == parents.size(), "size mismatch");
  for (std::size_t j = 0; j < local.size(); ++j) {
    const Transform l = local[j].to_transform();
    const std::int32_t p = parents[j];
    model[j] = p < 0 ? l : model[static_cast<std::size_t>(p)] * l;
  }
}

void model_to_local(Span<const std::int32_t> parents, Span<const Transform> model, Span<JointTransform> local) {
  CLOTHSIM_ASSERT(model.size() == parents.size() && local.size() == parents.size(), "size mismatch");
  for (std::size_t j = 0; j < local.size(); ++j) {
    const std::int32_t p = parents[j];
    local[j] = decompose(p < 0 ? model[j] : Transform(model[static_cast<std::size_t>(p)].inverse() * model[j]));
  }
}

void bind_at_rest_pose(Skeleton& s) {
  std::vector<Transform> model(s.joint_count());
  local_to_model(s, s.rest_local, model);
  for (std::size_t j = 0; j < model.size(); ++j) s.inverse_bind[j] = model[j].inverse();
}

// --- pose ------------------------------------------------------------------------------------

Pose rest_pose(const Skeleton& s) {
  Pose p;
  p.joints.resize(s.joint_count());
  local_to_model(s, s.rest_local, p.joints);
  return p;
}

Pose bind_pose(const Skeleton& s) {
  Pose p;
  p.joints.resize(s.joint_count());
  for (std::size_t j = 0; j < p.joints.size(); ++j) p.joints[j] = s.inverse_bind[j].inverse();
  return p;
}

Status validate_pose(const Pose& pose, std::size_t joint_count) {
  if (pose.joints.size() != joint_count)
    return make_error(ErrorCode::kInvalidArgument, "pose has " + std::to_string(pose.joints.size()) +
                                                       " joints, expected " + std::to_string(joint_count));
  if (!all_finite_below(pose.world.matrix(), kMaxMagnitude))
    return make_error(ErrorCode::kInvalidArgument, "pose world transform is not finite (or beyond 1e15)");
  if (!all_finite_below(pose.origin, kMaxMagnitude))
    return make_error(ErrorCode::kInvalidArgument, "pose origin is not finite (or beyond 1e15)");
  for (std::size_t j = 0; j < joint_count; ++j)
    if (!all_finite_below(pose.joints[j].matrix(), kMaxMagnitude))
      return make_error(ErrorCode::kInvalidArgument, "pose joint " + std::to_string(j) + " is not finite (or beyond 1e15)");
  return {};
}

// --- skinned mesh ----------------------------------------------------------------------------

SkinWeights make_skin_weights(const std::uint16_t* joints, const Real* weights, std::size_t count,
                              std::uint16_t fallback_joint) {
  SkinWeights out;
  // Insertion into a small sorted top-4 (largest first); ties keep the lower joint index first.
  int used = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Real w = weights[i];
    if (!(w > 0)) continue;
    // Merge a repeated joint.
    bool merged = false;
    for (int k = 0; k < used; ++k)
      if (out.joints[static_cast<std::size_t>(k)] == joints[i]) {
        out.weights[static_cast<std::size_t>(k)] += w;
        merged = true;
        break;
      }
    if (!merged) {
      if (used < kMaxInfluences) {
        out.joints[static_cast<std::size_t>(used)] = joints[i];
        out.weights[static_cast<std::size_t>(used)] = w;
        ++used;
      } else {
        // Replace the smallest if this one is larger.
        std::size_t smallest = 0;
        for (std::size_t k = 1; k < kMaxInfluences; ++k)
          if (out.weights[k] < out.weights[smallest]) smallest = k;
        if (w > out.weights[smallest]) {
          out.joints[smallest] = joints[i];
          out.weights[smallest] = w;
        }
      }
    }
    // Keep sorted, largest first.
    for (int k = 0; k + 1 < used; ++k)
      for (int m = k + 1; m < used; ++m)
        if (out.weights[static_cast<std::size_t>(m)] > out.weights[static_cast<std::size_t>(k)]) {
          std::swap(out.weights[static_cast<std::size_t>(m)], out.weights[static_cast<std::size_t>(k)]);
          std::swap(out.joints[static_cast<std::size_t>(m)], out.joints[static_cast<std::size_t>(k)]);
        }
  }
  const Real sum = out.sum();
  if (!(sum > 0)) return SkinWeights::rigid(fallback_joint);
  for (Real& w : out.weights) w /= sum;
  return out;
}

Status validate_skinned_mesh(const SkinnedMesh& skinned, std::size_t joint_count) {
  if (Status s = validate_mesh(skinned.mesh); !s) return s;
  if (skinned.weights.size() != skinned.mesh.positions.size())
    return make_error(ErrorCode::kInvalidArgument, "skinned mesh has " + std::to_string(skinned.weights.size()) +
                                                       " weight sets for " +
                                                       std::to_string(skinned.mesh.positions.size()) + " vertices");
  for (std::size_t v = 0; v < skinned.weights.size(); ++v) {
    const SkinWeights& w = skinned.weights[v];
    Real sum = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const Real wk = w.weights[static_cast<std::size_t>(k)];
      if (!std::isfinite(wk) || wk < 0)
        return make_error(ErrorCode::kInvalidArgument, "vertex " + std::to_string(v) + " has a negative or non-finite weight");
      if (wk > 0 && w.joints[static_cast<std::size_t>(k)] >= joint_count)
        return make_error(ErrorCode::kInvalidArgument, "vertex " + std::to_string(v) + " is weighted to joint " +
                                                           std::to_string(w.joints[static_cast<std::size_t>(k)]) +
                                                           " of " + std::to_string(joint_count));
      sum += wk;
    }
    if (std::abs(sum - 1) > kWeightSumTolerance)
      return make_error(ErrorCode::kInvalidArgument,
                        "weights of vertex " + std::to_string(v) + " sum to " + std::to_string(sum) + ", not 1");
  }
  return {};
}

// --- body ------------------------------------------------------------------------------------

std::int32_t Body::find_clip(std::string_view name) const {
  for (std::size_t i = 0; i < clips.size(); ++i)
    if (clips[i].name == name) return static_cast<std::int32_t>(i);
  return -1;
}

Status validate_body(const Body& body) {
  if (Status s = validate_skeleton(body.skeleton); !s) return s;
  if (Status s = validate_skinned_mesh(body.skin, body.skeleton.joint_count()); !s) return s;
  for (const AnimationClip& clip : body.clips)
    if (Status s = validate_clip(clip, body.skeleton); !s) return s;
  return {};
}

}  // namespace clothsim

// SPDX-License-Identifier: MIT
#include "clothsim/skinning.h"

#include <cmath>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace clothsim {

DualQuat DualQuat::from_transform(const Transform& t) {
  DualQuat dq;
  dq.real = rotation_of(t);  // joint scale is not representable
  const Vec3 tr = t.translation();
  const Quat tq(0, tr.x(), tr.y(), tr.z());
  const Quat d = tq * dq.real;
  dq.dual = Quat(Real(0.5) * d.w(), Real(0.5) * d.x(), Real(0.5) * d.y(), Real(0.5) * d.z());
  return dq;
}

Vec3 DualQuat::rotate(const Vec3& v) const { return real * v; }

Vec3 DualQuat::transform_point(const Vec3& p) const {
  const Vec3 rv = real.vec(), dv = dual.vec();
  const Real rw = real.w(), dw = dual.w();
  const Vec3 translation = Real(2) * (rw * dv - dw * rv + rv.cross(dv));
  return real * p + translation;
}

void compute_skin_matrices(Span<const Transform> inverse_bind, const Pose& pose, Span<Transform> skin) {
  CLOTHSIM_ASSERT(inverse_bind.size() == pose.joints.size() && skin.size() >= pose.joints.size(), "size mismatch");
  for (std::size_t j = 0; j < pose.joints.size(); ++j) skin[j] = pose.world * pose.joints[j] * inverse_bind[j];
}

namespace {

// One vertex of each method; the public loops below only choose which vertices.
inline void lbs_vertex(Span<const Transform> skin, const SkinWeights& w, const Vec3& p, const Vec3* n, Vec3& out_p,
                       Vec3* out_n) {
#if defined(__SSE2__)
  // The blended matrix's four columns (x, y, z and the bottom row's 0 or 1) in one register each,
  // with Eigen's own order of operations: m = w₀M₀ + w₁M₁ + ..., then m·p as c₀p₀ + (c₁p₁ + c₂p₂),
  // plus c₃. The same bits as the scalar path below (golden hashes).
  static_assert(std::is_same_v<Real, float>, "four floats a column");
  __m128 c[4];
  const Real* first = skin[w.joints[0]].data();
  const __m128 w0 = _mm_set1_ps(w.weights[0]);
  for (int j = 0; j < 4; ++j) c[j] = _mm_mul_ps(w0, _mm_loadu_ps(first + 4 * j));
  for (std::size_t k = 1; k < kMaxInfluences; ++k) {
    if (w.weights[k] == 0) continue;
    const Real* m = skin[w.joints[k]].data();
    const __m128 wk = _mm_set1_ps(w.weights[k]);
    for (int j = 0; j < 4; ++j) c[j] = _mm_add_ps(c[j], _mm_mul_ps(wk, _mm_loadu_ps(m + 4 * j)));
  }
  const auto linear = [&](const Vec3& v) {
    return _mm_add_ps(_mm_mul_ps(c[0], _mm_set1_ps(v.x())),
                      _mm_add_ps(_mm_mul_ps(c[1], _mm_set1_ps(v.y())), _mm_mul_ps(c[2], _mm_set1_ps(v.z()))));
  };
  alignas(16) Real lane[4];
  _mm_store_ps(lane, _mm_add_ps(linear(p), c[3]));
  out_p = Vec3(lane[0], lane[1], lane[2]);
  if (out_n != nullptr) {
    const __m128 r = linear(*n);
    _mm_store_ps(lane, r);
    const Real len = std::sqrt(lane[0] * lane[0] + (lane[1] * lane[1] + lane[2] * lane[2]));
    if (len > Real(1e-20)) {
      _mm_store_ps(lane, _mm_div_ps(r, _mm_set1_ps(len)));
      *out_n = Vec3(lane[0], lane[1], lane[2]);
    } else {
      *out_n = *n;
    }
  }
#else
  Eigen::Matrix<Real, 3, 4> m = w.weights[0] * skin[w.joints[0]].affine();
  for (std::size_t k = 1; k < kMaxInfluences; ++k)
    if (w.weights[k] != 0) m += w.weights[k] * skin[w.joints[k]].affine();
  out_p = m.leftCols<3>() * p + m.col(3);
  if (out_n != nullptr) {
    const Vec3 r = m.leftCols<3>() * *n;
    const Real len = r.norm();
    *out_n = len > Real(1e-20) ? Vec3(r / len) : *n;
  }
#endif
}

inline void dqs_vertex(Span<const DualQuat> dq, const SkinWeights& w, const Vec3& p, const Vec3* n, Vec3& out_p,
                       Vec3* out_n) {
  const DualQuat& first = dq[w.joints[0]];
  Vec4 real = w.weights[0] * first.real.coeffs();
  Vec4 dual = w.weights[0] * first.dual.coeffs();
  for (std::size_t k = 1; k < kMaxInfluences; ++k) {
    if (w.weights[k] == 0) continue;
    const DualQuat& q = dq[w.joints[k]];
    // Antipodality: blend in the hemisphere of the first influence.
    const Real sign = q.real.coeffs().dot(first.real.coeffs()) < 0 ? Real(-1) : Real(1);
    real += sign * w.weights[k] * q.real.coeffs();
    dual += sign * w.weights[k] * q.dual.coeffs();
  }
  const Real len = real.norm();
  DualQuat b;
  b.real.coeffs() = real / len;
  b.dual.coeffs() = dual / len;
  out_p = b.transform_point(p);
  if (out_n != nullptr) *out_n = b.rotate(*n).normalized();
}

}  // namespace

void skin_linear_blend(Span<const Transform> skin, Span<const SkinWeights> weights, Span<const Vec3> positions,
                       Span<const Vec3> normals, Span<Vec3> out_positions, Span<Vec3> out_normals) {
  CLOTHSIM_ASSERT(weights.size() == positions.size() && out_positions.size() == positions.size(), "size mismatch");
  const bool with_normals = !normals.empty() && !out_normals.empty();
  for (std::size_t v = 0; v < positions.size(); ++v)
    lbs_vertex(skin, weights[v], positions[v], with_normals ? &normals[v] : nullptr, out_positions[v],
               with_normals ? &out_normals[v] : nullptr);
}

void skin_dual_quaternion(Span<const DualQuat> dq, Span<const SkinWeights> weights, Span<const Vec3> positions,
                          Span<const Vec3> normals, Span<Vec3> out_positions, Span<Vec3> out_normals) {
  CLOTHSIM_ASSERT(weights.size() == positions.size() && out_positions.size() == positions.size(), "size mismatch");
  const bool with_normals = !normals.empty() && !out_normals.empty();
  for (std::size_t v = 0; v < positions.size(); ++v)
    dqs_vertex(dq, weights[v], positions[v], with_normals ? &normals[v] : nullptr, out_positions[v],
               with_normals ? &out_normals[v] : nullptr);
}

void skin_linear_blend_subset(Span<const Transform> skin, Span<const SkinWeights> weights, Span<const Vec3> positions,
                              Span<const Vec3> normals, Span<const std::uint32_t> indices, Span<Vec3> out_positions,
                              Span<Vec3> out_normals) {
  const bool with_normals = !normals.empty() && !out_normals.empty();
  for (std::uint32_t v : indices)
    lbs_vertex(skin, weights[v], positions[v], with_normals ? &normals[v] : nullptr, out_positions[v],
               with_normals ? &out_normals[v] : nullptr);
}

void skin_dual_quaternion_subset(Span<const DualQuat> dq, Span<const SkinWeights> weights, Span<const Vec3> positions,
                                 Span<const Vec3> normals, Span<const std::uint32_t> indices, Span<Vec3> out_positions,
                                 Span<Vec3> out_normals) {
  const bool with_normals = !normals.empty() && !out_normals.empty();
  for (std::uint32_t v : indices)
    dqs_vertex(dq, weights[v], positions[v], with_normals ? &normals[v] : nullptr, out_positions[v],
               with_normals ? &out_normals[v] : nullptr);
}

void skin_mesh(const SkinnedMesh& skinned, const Skeleton& skeleton, const Pose& pose, SkinningMethod method,
               std::vector<Vec3>& out_positions, std::vector<Vec3>* out_normals) {
  std::vector<Transform> skin(skeleton.joint_count());
  compute_skin_matrices(skeleton.inverse_bind, pose, skin);
  out_positions.resize(skinned.mesh.positions.size());
  std::vector<Vec3> rest_normals;
  if (out_normals != nullptr) {
    compute_vertex_normals(skinned.mesh.positions, skinned.mesh.triangles, rest_normals);
    out_normals->resize(rest_normals.size());
  }
  Span<const Vec3> nin = out_normals != nullptr ? Span<const Vec3>(rest_normals) : Span<const Vec3>();
  Span<Vec3> nout = out_normals != nullptr ? Span<Vec3>(*out_normals) : Span<Vec3>();
  if (method == SkinningMethod::kLinearBlend) {
    skin_linear_blend(skin, skinned.weights, skinned.mesh.positions, nin, out_positions, nout);
  } else {
    std::vector<DualQuat> dq(skin.size());
    for (std::size_t j = 0; j < skin.size(); ++j) dq[j] = DualQuat::from_transform(skin[j]);
    skin_dual_quaternion(dq, skinned.weights, skinned.mesh.positions, nin, out_positions, nout);
  }
}

}  // namespace clothsim

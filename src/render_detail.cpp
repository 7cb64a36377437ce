// SPDX-License-Identifier: MIT
#include "clothsim/render_detail.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "detail/edge_faces.h"
#include "detail/embedded_points.h"
#include "detail/normals.h"
#include "detail/render_features.h"

namespace clothsim {

namespace detail {

void detail_records(const RenderDetail& detail, Span<const Triangle> triangles, Span<const Vec3> x, Span<const Vec3> n,
                    Span<Vec3> unit_normals, Span<Real> records) {
  const std::size_t nt = triangles.size();
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* v = triangles[t].v;
    unit_normals[t] = unit_normal(face_normal(x[v[0]], x[v[1]], x[v[2]]));
  }
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* v = triangles[t].v;
    const Vec3& normal = unit_normals[t];
    const Vec3 u = unit_normal(x[v[1]] - x[v[0]]), w = normal.cross(u);
    Real* q = &records[kDetailRecord * t];
    q[0] = 1;
    for (int k = RenderDetail::kFeatures; k < kPaddedFeatures; ++k) q[k] = 0;
    Real reach = 0;
    for (int e = 0; e < 3; ++e) {
      const Vec3 edge = x[v[(e + 1) % 3]] - x[v[e]];
      const Real rest = detail.rest_length[3 * t + std::size_t(e)], length = edge.norm();
      reach = std::max(reach, rest);
      // Clamped: a torn or collapsed coarse mesh is far outside anything learned.
      q[1 + e] = rest > 0 ? std::clamp(length / rest - 1, Real(-0.5), Real(0.5)) : Real(0);
      // The sine of the dihedral angle (no atan2 per edge: it was a third of the stage).
      const std::int32_t other = detail.across[3 * t + std::size_t(e)];
      q[4 + e] = other >= 0 && length > 0 ? normal.cross(unit_normals[std::size_t(other)]).dot(edge) / length : Real(0);
      const Vec3& corner = n[v[e]];
      q[7 + 2 * e] = corner.dot(u);
      q[8 + 2 * e] = corner.dot(w);
    }
    Real* frame = q + kPaddedFeatures;
    for (int k = 0; k < 3; ++k) frame[k] = u[k], frame[3 + k] = w[k], frame[6 + k] = normal[k];
    frame[9] = reach;
  }
}

Vec3 detail_offset(const float* weights, const Real* record) {
  // Four partial sums per component, added in a fixed order: SSE and the plain loop give the same bits.
  Real lanes[3][4];
#if defined(__SSE2__)
  __m128 sum[3] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
  for (int k = 0; k < kPaddedFeatures; k += 4) {
    const __m128 q = _mm_loadu_ps(record + k);
    for (int c = 0; c < 3; ++c) sum[c] = _mm_add_ps(sum[c], _mm_mul_ps(q, _mm_loadu_ps(weights + kPaddedFeatures * c + k)));
  }
  for (int c = 0; c < 3; ++c) _mm_storeu_ps(lanes[c], sum[c]);
#else
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < 4; ++j) lanes[c][j] = 0;
  for (int k = 0; k < kPaddedFeatures; k += 4)
    for (int c = 0; c < 3; ++c)
      for (int j = 0; j < 4; ++j) lanes[c][j] += record[k + j] * weights[kPaddedFeatures * c + k + j];
#endif
  Real local[3];
  for (int c = 0; c < 3; ++c) local[c] = (lanes[c][0] + lanes[c][1]) + (lanes[c][2] + lanes[c][3]);
  const Real* frame = record + kPaddedFeatures;
  Vec3 offset;
  for (int c = 0; c < 3; ++c) offset[c] = local[0] * frame[c] + local[1] * frame[3 + c] + local[2] * frame[6 + c];
  const Real reach = frame[9];
  const Real len2 = offset.squaredNorm();
  if (!(len2 <= reach * reach)) offset = len2 > 0 && std::isfinite(len2) ? Vec3(offset * (reach / std::sqrt(len2))) : Vec3::Zero();
  return offset;
}

Groups triangles_around_vertices(Span<const Triangle> triangles, std::size_t vertex_count) {
  return group_by_key(triangles.size(), vertex_count, [&](std::size_t t, auto emit) {
    for (std::uint32_t v : triangles[t].v) emit(v, static_cast<std::uint32_t>(t));
  });
}

void smooth_normals(Span<const Vec3> positions, Span<const Triangle> triangles, Span<const std::uint32_t> around_begin,
                    Span<const std::uint32_t> around, Span<Vec3> faces, Span<Vec3> normals) {
  for (std::size_t t = 0; t < triangles.size(); ++t)
    faces[t] = face_normal(positions[triangles[t].v[0]], positions[triangles[t].v[1]], positions[triangles[t].v[2]]);
  for (std::size_t v = 0; v < normals.size(); ++v) {
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = around_begin[v]; k < around_begin[v + 1]; ++k) sum += faces[around[k]];
    normals[v] = unit_normal(sum);
  }
}

}  // namespace detail

namespace {

constexpr int kF = RenderDetail::kFeatures;
constexpr int kUpper = kF * (kF + 1) / 2;  // FᵀF's upper triangle

}  // namespace

Result<RenderDetailTrainer> RenderDetailTrainer::create(std::shared_ptr<const GarmentAsset> coarse, const TriangleMesh& render,
                                                        const RenderMeshSettings& settings) {
  if (!coarse) return make_error(ErrorCode::kInvalidArgument, "render detail: no asset");
  Result<RenderMesh> drawn = RenderMesh::create(coarse, render, settings);
  if (!drawn) return drawn.error();
  RenderDetailTrainer out;
  out.m_asset = std::move(coarse);
  out.m_drawn = std::move(drawn.value());
  const TriangleMesh& sim = out.m_asset->mesh;
  const std::size_t nt = sim.triangles.size(), nv = render.positions.size();
  RenderDetail& shape = out.m_shape;
  shape.curved = settings.curved;
  shape.triangle.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) shape.triangle[v] = out.m_drawn->embedding()[v].triangle;
  shape.rest_length.resize(3 * nt);
  for (std::uint32_t t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e)
      shape.rest_length[3 * t + std::size_t(e)] = (sim.positions[sim.triangles[t].v[(e + 1) % 3]] - sim.positions[sim.triangles[t].v[e]]).norm();
  // Which of face f's edges (v[k], v[k+1]) is (a, b).
  const auto edge_of = [&](std::uint32_t f, std::uint32_t a, std::uint32_t b) {
    const std::uint32_t* v = sim.triangles[f].v;
    int k = 0;
    while (k < 2 && std::minmax(v[k], v[(k + 1) % 3]) != std::minmax(a, b)) ++k;
    return 3 * std::size_t(f) + std::size_t(k);
  };
  shape.across.assign(3 * nt, -1);
  for (const detail::EdgeFaces& e : detail::edges_with_faces(sim.triangles, sim.positions.size())) {
    if (e.face[1] == detail::kNoFace) continue;  // a boundary
    shape.across[edge_of(e.face[0], e.a, e.b)] = std::int32_t(e.face[1]);
    shape.across[edge_of(e.face[1], e.a, e.b)] = std::int32_t(e.face[0]);
  }
  out.m_ftf.assign(std::size_t(kUpper) * nv, 0);
  out.m_ftr.assign(std::size_t(3 * kF) * nv, 0);
  out.m_records.resize(std::size_t(detail::kDetailRecord) * nt);
  out.m_unit_normals.resize(nt);
  return out;
}

Status RenderDetailTrainer::add_frame(const Garment& coarse, Span<const Vec3> fine_positions) {
  if (&coarse.asset() != m_asset.get()) return make_error(ErrorCode::kInvalidArgument, "render detail: the garment is of another asset");
  const std::size_t nv = m_shape.triangle.size();
  if (fine_positions.size() != nv)
    return make_error(ErrorCode::kInvalidArgument, "render detail: " + std::to_string(fine_positions.size()) +
                                                       " fine positions for " + std::to_string(nv) + " render vertices");
  for (std::size_t v = 0; v < nv; ++v)
    if (!fine_positions[v].allFinite())
      return make_error(ErrorCode::kInvalidArgument, "render detail: fine position " + std::to_string(v) + " is not finite");
  if (Status s = m_drawn->update(coarse); !s) return s;
  const Real* records = m_records.data();
  detail::detail_records(m_shape, m_asset->mesh.triangles, coarse.positions(), coarse.normals(), Span<Vec3>(m_unit_normals),
                         Span<Real>(m_records));
  for (std::size_t v = 0; v < nv; ++v) {
    const Real* q = records + std::size_t(detail::kDetailRecord) * m_shape.triangle[v];
    const Real* frame = q + detail::kPaddedFeatures;
    const Vec3 d = fine_positions[v] - m_drawn->positions()[v];
    const double r[3] = {d.dot(Vec3(frame[0], frame[1], frame[2])), d.dot(Vec3(frame[3], frame[4], frame[5])),
                         d.dot(Vec3(frame[6], frame[7], frame[8]))};
    double* ftf = &m_ftf[std::size_t(kUpper) * v];
    double* ftr = &m_ftr[std::size_t(3 * kF) * v];
    for (int i = 0, k = 0; i < kF; ++i) {
      for (int j = i; j < kF; ++j) ftf[k++] += double(q[i]) * q[j];
      for (int c = 0; c < 3; ++c) ftr[3 * i + c] += double(q[i]) * r[c];
    }
  }
  ++m_frames;
  return {};
}

Result<std::shared_ptr<const RenderDetail>> RenderDetailTrainer::finish(Real ridge) const {
  if (m_frames == 0) return make_error(ErrorCode::kInvalidArgument, "render detail: no frame to learn from");
  if (!(ridge >= 0) || !std::isfinite(ridge)) return make_error(ErrorCode::kInvalidArgument, "render detail: ridge must be >= 0");
  auto out = std::make_shared<RenderDetail>(m_shape);
  const std::size_t nv = m_shape.triangle.size();
  out->weights.assign(std::size_t(3 * kF) * nv, 0.0f);
  out->frames = m_frames;
  Eigen::Matrix<double, kF, kF> a;
  Eigen::Matrix<double, kF, 3> b;
  for (std::size_t v = 0; v < nv; ++v) {
    const double* ftf = &m_ftf[std::size_t(kUpper) * v];
    for (int i = 0, k = 0; i < kF; ++i)
      for (int j = i; j < kF; ++j, ++k) a(i, j) = a(j, i) = ftf[k];
    // The ridge scales with the frames, so that it means the same for any number of them; a
    // small floor keeps features that never vary (a flat boundary's angles) solvable.
    a.diagonal().array() += double(ridge) * m_frames + 1e-12 * m_frames;
    for (int i = 0; i < kF; ++i)
      for (int c = 0; c < 3; ++c) b(i, c) = m_ftr[std::size_t(3 * kF) * v + std::size_t(3 * i + c)];
    const Eigen::Matrix<double, kF, 3> w = a.ldlt().solve(b);
    if (!w.allFinite()) continue;  // no detail there
    for (int i = 0; i < kF; ++i)
      for (int c = 0; c < 3; ++c) out->weights[std::size_t(3 * kF) * v + std::size_t(3 * i + c)] = static_cast<float>(w(i, c));
  }
  return std::shared_ptr<const RenderDetail>(std::move(out));
}

Result<TrackedFineGarment> TrackedFineGarment::create(std::shared_ptr<const GarmentAsset> coarse, std::shared_ptr<const GarmentAsset> fine,
                                                      const GarmentSettings& settings) {
  if (!coarse || !fine) return make_error(ErrorCode::kInvalidArgument, "tracked fine garment: no asset");
  Result<std::vector<EmbeddedPoint>> coarse_on_fine = embed_render_mesh(*fine, coarse->mesh);
  if (!coarse_on_fine) return coarse_on_fine.error();
  Result<std::vector<EmbeddedPoint>> fine_on_coarse = embed_render_mesh(*coarse, fine->mesh);  // flat: it spreads the move
  if (!fine_on_coarse) return fine_on_coarse.error();
  Result<Garment> g = Garment::create(fine, settings);
  if (!g) return g.error();
  TrackedFineGarment out(std::move(g.value()));
  out.m_coarse = std::move(coarse);
  out.m_coarse_on_fine = std::move(coarse_on_fine.value());
  out.m_fine_on_coarse = std::move(fine_on_coarse.value());
  const std::size_t nc = out.m_coarse->vertex_count(), nf = fine->vertex_count();
  out.m_on_fine.resize(nc), out.m_on_fine_normals.resize(nc), out.m_error.resize(nc);
  out.m_pull.resize(nf), out.m_tracked.resize(nf);
  return out;
}

Status TrackedFineGarment::step(const Garment& coarse, const Pose& pose, Real dt) {
  if (&coarse.asset() != m_coarse.get()) return make_error(ErrorCode::kInvalidArgument, "tracked fine garment: the garment is of another asset");
  if (!m_fine.step(pose, dt).ok()) return make_error(ErrorCode::kInvalidArgument, "tracked fine garment: the fine step failed");
  detail::interpolate_embedded(Span<const EmbeddedPoint>(m_coarse_on_fine), m_fine.positions(), m_fine.normals(), Span<Vec3>(m_on_fine),
                               Span<Vec3>(m_on_fine_normals));
  for (std::size_t c = 0; c < m_error.size(); ++c) m_error[c] = coarse.positions()[c] - m_on_fine[c];
  detail::interpolate_embedded_values(Span<const EmbeddedPoint>(m_fine_on_coarse), Span<const Vec3>(m_error), Span<Vec3>(m_pull));
  for (std::size_t v = 0; v < m_tracked.size(); ++v) m_tracked[v] = m_fine.positions()[v] + m_pull[v];
  return m_fine.set_positions(Span<const Vec3>(m_tracked));
}

Result<std::shared_ptr<const RenderDetail>> train_render_detail(std::shared_ptr<const GarmentAsset> coarse,
                                                                std::shared_ptr<const GarmentAsset> fine,
                                                                const GarmentSettings& settings,
                                                                const std::function<void(double, Pose&)>& pose_at,
                                                                const RenderDetailSettings& detail) {
  if (!coarse || !fine) return make_error(ErrorCode::kInvalidArgument, "render detail: no asset");
  if (!pose_at) return make_error(ErrorCode::kInvalidArgument, "render detail: no pose_at");
  if (detail.frames < 1 || detail.skip_frames < 0 || !(detail.fps > 0) || !std::isfinite(detail.fps))
    return make_error(ErrorCode::kInvalidArgument, "render detail: frames must be >= 1, skip_frames >= 0 and fps > 0");
  Result<RenderDetailTrainer> trainer = RenderDetailTrainer::create(coarse, fine->mesh, detail.render);
  if (!trainer) return trainer.error();
  Result<Garment> gc = Garment::create(coarse, settings);
  if (!gc) return gc.error();
  Result<TrackedFineGarment> gf = TrackedFineGarment::create(coarse, fine, settings);
  if (!gf) return gf.error();
  Pose pose;
  const Real dt = 1 / detail.fps;
  for (int f = 0; f < detail.skip_frames + detail.frames; ++f) {
    pose_at(double(f + 1) / double(detail.fps), pose);
    if (!gc->step(pose, dt).ok()) return make_error(ErrorCode::kInvalidArgument, "render detail: the coarse step failed");
    if (Status s = gf->step(gc.value(), pose, dt); !s) return s.error();
    if (f < detail.skip_frames) continue;
    if (Status s = trainer->add_frame(gc.value(), gf->positions()); !s) return s.error();
  }
  return trainer->finish(detail.ridge);
}

}  // namespace clothsim

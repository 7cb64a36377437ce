// SPDX-License-Identifier: MIT
//
// MakeHuman's body, rig, weights, `.mhclo` garments and a CMU walk (../shared/data, skipped when
// absent), checked against what the data README states and against a second, plain reading of
// the files; and the raw OBJ reader on files the test writes itself.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "support/test_support.h"

namespace clothsim {
namespace {

constexpr const char* kBase = "makehuman/3dobjs/base.obj";
constexpr const char* kRig = "mpfb2/rigs/rig.cmu_mb.json";
constexpr const char* kWeights = "mpfb2/rigs/weights.cmu_mb.json";
constexpr const char* kTPose = "mpfb2/poses/cmu_mb_fk/t-pose.json";
constexpr const char* kWalk = "cmu-mocap/12_03.bvh";
const char* const kSuits[] = {"female_elegantsuit01", "female_casualsuit02", "male_casualsuit04"};

std::string suit_path(const char* name) { return std::string("makehuman/clothes/") + name + "/" + name + ".mhclo"; }

// One load for the whole file: the body takes about 0.1 s.
const io::RiggedBody* makehuman() {
  static const std::optional<io::RiggedBody> body = []() -> std::optional<io::RiggedBody> {
    const auto base = test::data_file(kBase), rig = test::data_file(kRig), weights = test::data_file(kWeights);
    if (base.empty() || rig.empty() || weights.empty()) return std::nullopt;
    Result<io::RiggedBody> r = io::load_rigged_body(base.string(), rig.string(), weights.string());
    if (!r) {
      ADD_FAILURE() << r.message();
      return std::nullopt;
    }
    return std::move(r.value());
  }();
  return body ? &*body : nullptr;
}

#define REQUIRE_MAKEHUMAN(var)                   \
  CLOTHSIM_REQUIRE_DATA(var##_base_file, kBase); \
  const io::RiggedBody* var = makehuman();       \
  ASSERT_NE(var, nullptr)

TEST(RawObj, KeepsTheFileOrderGroupsAndRelativeIndices) {
  const std::string path = ::testing::TempDir() + "raw.obj";
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng first\nf 1/1 2/2 3/3 4/4\ng second\nv 0 0 1\nf -1 1 2\ng first\nf 3 "
           "4 5\n";
  }
  io::ImportSettings dm;
  dm.units = io::Units::kDecimetres;
  Result<io::RawObj> obj = io::read_obj(path, dm);
  ASSERT_TRUE(obj) << obj.message();
  ASSERT_EQ(obj->positions.size(), 5u);
  EXPECT_NEAR(obj->positions[2].x(), 0.1f, 1e-7f);  // decimetres → metres, order kept
  ASSERT_EQ(obj->triangles.size(), 4u);             // the quad as a fan of two
  EXPECT_EQ(obj->triangles[2].v[0], 4u);            // -1 = the last vertex read
  EXPECT_EQ(obj->groups, (std::vector<std::string>{"first", "second"}));
  EXPECT_EQ(obj->triangle_group, (std::vector<std::uint32_t>{0, 0, 1, 0}));
  EXPECT_EQ(obj->group_vertices("second"), (std::vector<std::uint32_t>{0, 1, 4}));
  EXPECT_TRUE(obj->group_vertices("none").empty());
}

TEST(RawObj, RefusesBadFilesWithTheLine) {
  const std::string path = ::testing::TempDir() + "bad.obj";
  for (const char* text : {"v 0 0 0\nv 1 0 0\nf 1 2 3\n", "v 0 0 nan\n", "v 0 0 0\nf 1 x 1\n", ""}) {
    std::ofstream(path) << text;
    Result<io::RawObj> obj = io::read_obj(path);
    EXPECT_FALSE(obj) << text;
  }
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
  EXPECT_NE(io::read_obj(path).message().find("line 3"), std::string::npos);
  EXPECT_EQ(io::read_obj(::testing::TempDir() + "missing.obj").error().code, ErrorCode::kIoError);
}

// A rig or weights file of the wrong shape is an error with the file's name, never a throw.
TEST(RiggedBody, MalformedRigAndWeightsAreErrors) {
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\ng body\nf 1 2 3\n";
  std::ofstream(dir + "good.json")
      << R"({"Hips": {"parent": "", "roll": 0, "head": {"strategy": "MEAN", "vertex_indices": [0]},
                                           "tail": {"strategy": "MEAN", "vertex_indices": [2]}}})";
  std::ofstream(dir + "weights.json") << R"({"weights": {"Hips": [[0, 1.0], [1, 1.0], [2, 1.0]]}})";
  Result<io::RiggedBody> good = io::load_rigged_body(dir + "tri.obj", dir + "good.json", dir + "weights.json");
  ASSERT_TRUE(good) << good.message();
  EXPECT_EQ(good->body.skeleton.joint_count(), 1u);
  for (const char* rig :
       {R"({"Hips": {"head": {"strategy": 5}, "tail": 3}})", R"({"Hips": 1})", R"([1, 2])", "{",
        R"({"A": {"parent": "B", "head": {"vertex_indices": [0]}, "tail": {"vertex_indices": [1]}}})"}) {
    std::ofstream(dir + "bad.json") << rig;
    Result<io::RiggedBody> r = io::load_rigged_body(dir + "tri.obj", dir + "bad.json", dir + "weights.json");
    ASSERT_FALSE(r) << rig;
    EXPECT_NE(r.message().find("bad.json"), std::string::npos) << r.message();
  }
  for (const char* weights : {R"({"weights": {"Hips": [[0]]}})", R"({"weights": {"Hips": 3}})", R"({"weights": [1]})",
                              R"({"weights": {"Hips": [["a", 1.0]]}})"}) {
    std::ofstream(dir + "badw.json") << weights;
    EXPECT_FALSE(io::load_rigged_body(dir + "tri.obj", dir + "good.json", dir + "badw.json")) << weights;
  }
}

TEST(MakeHuman, BodyHasTheRigsBonesNormalisedWeightsAndSkinsToItself) {
  REQUIRE_MAKEHUMAN(human);
  const Body& body = human->body;
  EXPECT_EQ(body.skeleton.joint_count(), 31u);
  EXPECT_EQ(human->mesh.positions.size(), 19158u);     // every raw `v` line, helpers included
  EXPECT_EQ(body.skin.mesh.positions.size(), 13380u);  // group `body` only
  for (const char* bone : {"Hips", "LeftUpLeg", "LeftHandFinger1", "RThumb", "Head"})
    EXPECT_GE(body.skeleton.find(bone), 0) << bone;
  for (std::size_t v = 0; v < body.skin.weights.size(); ++v) {
    const SkinWeights& w = body.skin.weights[v];
    ASSERT_NEAR(w.sum(), 1, 1e-5) << v;
    for (Real x : w.weights) ASSERT_GE(x, 0) << v;
  }
  // Rest pose: linear blend skinning gives base.obj back.
  std::vector<Vec3> skinned;
  skin_mesh(body.skin, body.skeleton, bind_pose(body.skeleton), SkinningMethod::kLinearBlend, skinned);
  Real worst = 0;
  for (std::size_t v = 0; v < skinned.size(); ++v)
    worst = std::max(worst, (skinned[v] - body.skin.mesh.positions[v]).norm());
  EXPECT_LT(worst, 1e-5f);
  // Raw order: body vertex v is base.obj's v-th `v` line (the body group comes first).
  for (std::size_t v = 0; v < body.skin.mesh.positions.size(); v += 997)
    EXPECT_EQ(body.skin.mesh.positions[v], human->mesh.positions[human->body_to_mesh[v]]);
}

TEST(MakeHuman, TPoseFileRaisesTheArms) {
  REQUIRE_MAKEHUMAN(human);
  CLOTHSIM_REQUIRE_DATA(t_pose_file, kTPose);
  const Skeleton& s = human->body.skeleton;
  Result<std::vector<JointTransform>> t_pose = io::load_mpfb_pose(t_pose_file.string(), s);
  ASSERT_TRUE(t_pose) << t_pose.message();
  std::vector<Transform> rest(s.joint_count()), t(s.joint_count());
  local_to_model(s, s.rest_local, rest);
  local_to_model(s, *t_pose, t);
  // The bones' frames follow Blender's (Y along the bone), so Blender's angles hold: the upper
  // arms, sloping down 50° at rest (an A-pose), become horizontal.
  for (const char* arm : {"LeftArm", "RightArm"}) {
    const auto j = static_cast<std::size_t>(s.find(arm));
    EXPECT_LT(rest[j].linear().col(1).y(), -0.6f) << arm;
    EXPECT_NEAR(t[j].linear().col(1).y(), 0, 0.15f) << arm;
    EXPECT_GT(std::fabs(t[j].linear().col(1).x()), 0.97f) << arm;
  }
}

TEST(MakeHuman, DefaultRigAndMhwWeightsLoad) {
  REQUIRE_MAKEHUMAN(human);
  CLOTHSIM_REQUIRE_DATA(rig, "makehuman/rigs/default.mhskel");
  CLOTHSIM_REQUIRE_DATA(weights, "makehuman/rigs/default_weights.mhw");
  Result<io::RiggedBody> r = io::load_rigged_body(test::data_file(kBase).string(), rig.string(), weights.string());
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->body.skeleton.joint_count(), 163u);
  std::vector<Vec3> skinned;
  skin_mesh(r->body.skin, r->body.skeleton, bind_pose(r->body.skeleton), SkinningMethod::kLinearBlend, skinned);
  for (std::size_t v = 0; v < skinned.size(); v += 101)
    ASSERT_LT((skinned[v] - r->body.skin.mesh.positions[v]).norm(), 1e-5f);
}

// The data README's formula, read straight from the files (decimetres): a second implementation.
std::vector<Vec3> formula_positions(const std::string& mhclo, const std::string& base_obj) {
  std::vector<Vec3> base;
  std::ifstream obj(base_obj);
  for (std::string line; std::getline(obj, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream in(line.substr(2));
    Vec3 p;
    in >> p.x() >> p.y() >> p.z();
    base.push_back(p);
  }
  std::ifstream in(mhclo);
  Vec3 scale = Vec3::Ones();
  std::vector<Vec3> out;
  bool verts = false;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "x_scale" || key == "y_scale" || key == "z_scale") {
      const int axis = key[0] - 'x';
      std::size_t a = 0, b = 0;
      Real ref = 0;
      words >> a >> b >> ref;
      scale[axis] = std::fabs(base[a][axis] - base[b][axis]) / ref;
    } else if (key == "verts") {
      verts = true;
    } else if (key == "delete_verts") {
      verts = false;
    } else if (verts && !key.empty()) {
      std::istringstream v(line);
      std::size_t i[3];
      Real w[3];
      Vec3 d;
      v >> i[0] >> i[1] >> i[2] >> w[0] >> w[1] >> w[2] >> d.x() >> d.y() >> d.z();
      Vec3 p = d.cwiseProduct(scale);
      for (int k = 0; k < 3; ++k) p += w[k] * base[i[k]];
      out.push_back(p * Real(0.1));  // decimetres → metres
    }
  }
  return out;
}

std::size_t count_delete_verts_below(const std::string& mhclo, long limit) {
  std::ifstream in(mhclo);
  std::size_t n = 0;
  bool on = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("delete_verts", 0) == 0) {
      on = true;
      continue;
    }
    if (!on) continue;
    std::istringstream words(line);
    std::vector<std::string> t;
    for (std::string w; words >> w;) t.push_back(w);
    for (std::size_t k = 0; k < t.size(); ++k) {
      long a = std::stol(t[k]), b = a;
      if (k + 2 < t.size() && t[k + 1] == "-") {
        b = std::stol(t[k + 2]);
        k += 2;
      }
      for (long v = a; v <= b; ++v) n += v < limit ? 1 : 0;
    }
  }
  return n;
}

TEST(MakeHuman, MhcloGarmentsLandWhereTheBindingSays) {
  REQUIRE_MAKEHUMAN(human);
  for (const char* suit : kSuits) {
    CLOTHSIM_REQUIRE_DATA(path, suit_path(suit));
    io::MhcloSettings exact;
    exact.push_out = 0;
    Result<io::MhcloGarment> g = io::load_mhclo(path.string(), *human, exact);
    ASSERT_TRUE(g) << g.message();
    const std::vector<Vec3> expected = formula_positions(path.string(), test::data_file(kBase).string());
    ASSERT_EQ(g->mesh.positions.size(), expected.size()) << suit;
    Real worst = 0;
    for (std::size_t i = 0; i < expected.size(); ++i)
      worst = std::max(worst, (g->mesh.positions[i] - expected[i]).norm());
    EXPECT_LT(worst, 1e-3f) << suit;
    EXPECT_EQ(g->z_depth, 50) << suit;
    EXPECT_EQ(g->hidden_body_vertices.size(), count_delete_verts_below(path.string(), 13380)) << suit;
    EXPECT_GT(g->hidden_body_vertices.size(), 1000u) << suit;
    EXPECT_EQ(g->pushed_out, 0u);
    for (const SkinWeights& w : g->skin) ASSERT_NEAR(w.sum(), 1, 1e-4) << suit;
  }
}

// Generalised winding number of a closed-ish triangle mesh at p (Jacobson et al. 2013).
double winding_number(const TriangleMesh& mesh, const Vec3& p) {
  double total = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = (mesh.positions[t.v[0]] - p).cast<double>(),
                          b = (mesh.positions[t.v[1]] - p).cast<double>(),
                          c = (mesh.positions[t.v[2]] - p).cast<double>();
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double det = a.dot(b.cross(c));
    const double div = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2 * std::atan2(det, div);
  }
  return total / (4 * kPi);
}

TEST(MakeHuman, PushOutLeavesAlmostNoVertexInsideTheBody) {
  REQUIRE_MAKEHUMAN(human);
  const TriangleMesh& skin = human->body.skin.mesh;
  const TriangleBvh bvh(skin.positions, skin.triangles);
  std::vector<Vec3> normals;
  compute_vertex_normals(skin.positions, skin.triangles, normals);
  for (const char* suit : kSuits) {
    CLOTHSIM_REQUIRE_DATA(path, suit_path(suit));
    Result<io::MhcloGarment> g = io::load_mhclo(path.string(), *human);
    ASSERT_TRUE(g) << g.message();
    EXPECT_GT(g->pushed_out, 0u) << suit;  // the binding does leave some inside
    std::size_t deep = 0;
    for (const Vec3& p : g->mesh.positions) {
      const ClosestPoint cp = bvh.closest_point(p);
      if (cp.distance <= 1e-3f) continue;
      // The winding number (the check's definition of inside) costs a pass over the whole body:
      // it decides only near the skin, where the normal's side may disagree with it; 5 mm out along
      // the skin's normal is outside for this body.
      const Triangle& t = skin.triangles[cp.triangle];
      const Vec3 n = interpolate(normals, t, cp.barycentric);
      if ((p - cp.point).dot(n.normalized()) > 0.005f) continue;
      if (winding_number(skin, p) > 0.5) ++deep;
    }
    EXPECT_LE(double(deep), 0.005 * double(g->mesh.positions.size()))
        << suit << ": " << deep << " vertices more than 1 mm inside";
  }
}

TEST(MakeHuman, MhcloErrorsNameTheProblem) {
  REQUIRE_MAKEHUMAN(human);
  const std::string path = ::testing::TempDir() + "bad.mhclo";
  std::ofstream(path) << "name bad\nobj_file nothere.obj\nverts 0\n1 2 3 0.3 0.3 0.4 0 0 0\n";
  EXPECT_EQ(io::load_mhclo(path, *human).error().code, ErrorCode::kIoError);
  std::ofstream(path) << "name bad\nobj_file x.obj\nverts 0\n1 2 99999 0.3 0.3 0.4 0 0 0\n";
  EXPECT_NE(io::load_mhclo(path, *human).message().find("not in the body mesh"), std::string::npos);
  std::ofstream(path) << "name bad\nobj_file x.obj\nverts 0\n1 2 3 0.3 0.3 0.4 0 0 0\ndelete_verts\n-5 - 3\n";
  EXPECT_NE(io::load_mhclo(path, *human).message().find("delete_verts"), std::string::npos);
  std::ofstream(path) << "name bad\nverts 0\n1 2 3 0.3 0.3 0.4 0 0 0\n";
  EXPECT_NE(io::load_mhclo(path, *human).message().find("obj_file"), std::string::npos);
}

TEST(MakeHuman, RetargetedWalkKeepsTheFeetDownAndMovesForward) {
  REQUIRE_MAKEHUMAN(human);
  CLOTHSIM_REQUIRE_DATA(walk_file, kWalk);
  CLOTHSIM_REQUIRE_DATA(t_pose_file, kTPose);
  Result<Body> walk = io::load_body(walk_file.string());
  ASSERT_TRUE(walk) << walk.message();
  ASSERT_EQ(walk->clips.size(), 1u);
  const Body& body = human->body;
  RetargetSettings settings;
  settings.target_reference = io::load_mpfb_pose(t_pose_file.string(), body.skeleton).value();
  RetargetReport report;
  Result<AnimationClip> clip = retarget_clip(walk->skeleton, walk->clips[0], body.skeleton, settings, &report);
  ASSERT_TRUE(clip) << clip.message();
  EXPECT_EQ(report.matched.size(), 31u);  // LeftHandIndex1 → LeftHandFinger1 included
  EXPECT_TRUE(report.unmatched_target.empty());
  EXPECT_EQ(report.root, "Hips");
  EXPECT_NEAR(report.scale, 0.0564f, 0.002f);           // the data README's estimate from the leg length
  EXPECT_NEAR(clip->duration, 564.0f / 120.0f, 1e-3f);  // frame 0 (the T-pose) dropped

  Real rest_lowest = 1e9f;
  for (const Vec3& p : body.skin.mesh.positions) rest_lowest = std::min(rest_lowest, p.y());
  Pose pose;
  std::vector<Vec3> skinned;
  const auto lowest_at = [&](Real t) {
    sample_pose(*clip, body.skeleton, t, WrapMode::kClamp, pose);
    skin_mesh(body.skin, body.skeleton, pose, SkinningMethod::kLinearBlend, skinned);
    Real low = 1e9f;
    for (const Vec3& p : skinned) low = std::min(low, p.y());
    return low;
  };
  EXPECT_NEAR(lowest_at(0), rest_lowest, 0.05f);  // the first frame after the T-pose
  const Vec3 start = pose.joints[0].translation();
  for (Real t = 0.5f; t < clip->duration; t += 0.5f) EXPECT_NEAR(lowest_at(t), rest_lowest, 0.05f) << "t = " << t;
  sample_pose(*clip, body.skeleton, clip->duration, WrapMode::kClamp, pose);
  const Vec3 travel = pose.joints[0].translation() - start;
  EXPECT_GT(travel.z(), 3.0f);  // MakeHuman faces +Z: 4.7 s of walking forward
  EXPECT_LT(std::fabs(travel.x()), 0.5f);
}

}  // namespace
}  // namespace clothsim

// SPDX-License-Identifier: MIT
//
// Asset import: the real files of ../shared/data against the facts its README lists (skipped
// when the folder is absent), procedural files for units, axes, welding and colours, and
// malformed files generated here.
#include <gtest/gtest.h>

#include <sstream>

#include <fstream>
#include <random>

#include "clothsim/clothsim.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

struct ClipFact {
  const char* name;
  double seconds;
};

struct BodyFact {
  const char* file;
  std::size_t meshes;
  std::size_t bones;  // distinct bones the meshes name (the README's "bones")
  std::vector<ClipFact> clips;
  const char* warning = nullptr;  // a warning the import must report
  io::Units units = io::Units::kMetres;
};

const std::vector<BodyFact>& body_facts() {
  static const std::vector<BodyFact> facts = {
      {"assimp/X/BCN_Epileptic.X", 3, 54, {{"Epileptisch", 3.30}}},
      {"assimp-nonbsd/X/dwarf.x", 2, 40, {{"AnimationSet0", 55.0 / 25.0}}, "no ticks per second: using 25"},
      {"assimp/X/Testwuson.X", 1, 37, {{"Wuson_Run", 0.967}, {"Wuson_Walk", 3.60}, {"Wuson_Bind", 0.0}}},
      {"assimp/X/anim_test.x", 1, 4, {{"cylinder_test", 1.0}}, "missing from the node hierarchy"},
      {"khronos-gltf/CesiumMan/CesiumMan.glb", 1, 19, {{"clip0", 2.0}}},
      {"raylib/robot.glb", 19, 43,
       {{"Robot_Dance", 3.333}, {"Robot_Death", 0.958}, {"Robot_Idle", 3.333}, {"Robot_Jump", 0.708}, {"Robot_No", 1.667},
        {"Robot_Punch", 0.833}, {"Robot_Running", 0.958}, {"Robot_Sitting", 0.417}, {"Robot_Standing", 0.417},
        {"Robot_ThumbsUp", 1.583}, {"Robot_Walking", 0.958}, {"Robot_WalkJump", 0.833}, {"Robot_Wave", 1.833},
        {"Robot_Yes", 1.667}}},
      {"raylib/greenman.glb", 1, 12, {{"0_pose", 0.167}, {"1_idle", 2.5}, {"2_move", 1.25}, {"3_attack", 0.833}}},
      {"ufbx/maya_kenney_character_7700_binary.fbx", 1, 45, {{"Take 001", 20.0 / 24.0}}, nullptr, io::Units::kCentimetres},
      {"assimp/glTF2/simple_skin/simple_skin.gltf", 1, 2, {{"clip0", 5.5}}},
  };
  return facts;
}

bool has_warning(const std::vector<std::string>& warnings, const std::string& text) {
  for (const std::string& w : warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

std::filesystem::path temp_file(const std::string& name, const std::string& content) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "clothsim_import_tests";
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(ImportRealData, EveryBodyMatchesTheDataReadme) {
  if (test::data_file("README.md").empty()) GTEST_SKIP() << "shared data not found at " << test::data_dir();
  for (const BodyFact& fact : body_facts()) {
    const std::filesystem::path file = test::data_file(fact.file);
    ASSERT_FALSE(file.empty()) << fact.file;
    io::ImportSettings s;
    s.units = fact.units;
    Result<io::ImportInfo> info = io::inspect(file.string(), s);
    ASSERT_TRUE(info.ok()) << info.message();
    EXPECT_EQ(info->meshes.size(), fact.meshes) << fact.file;
    EXPECT_EQ(info->bones, fact.bones) << fact.file;
    EXPECT_LE(info->weighted_bones, info->bones) << fact.file;
    EXPECT_GE(info->joints, info->bones) << fact.file;
    ASSERT_EQ(info->clips.size(), fact.clips.size()) << fact.file;
    for (std::size_t c = 0; c < fact.clips.size(); ++c) {
      EXPECT_EQ(info->clips[c].name, fact.clips[c].name) << fact.file;
      EXPECT_NEAR(info->clips[c].duration_s, fact.clips[c].seconds, 0.005) << fact.file << " " << fact.clips[c].name;
    }
    if (fact.warning != nullptr) {
      EXPECT_TRUE(has_warning(info->warnings, fact.warning)) << fact.file << " should warn: " << fact.warning;
    }

    Result<Body> body = io::load_body(file.string(), s);
    ASSERT_TRUE(body.ok()) << body.message();
    EXPECT_TRUE(validate_body(body.value()).ok());
    EXPECT_EQ(body->skin.mesh.positions.size(), info->vertices);
    EXPECT_EQ(body->source_mesh.size(), body->skin.mesh.positions.size());
    // Skinning with the bind pose reproduces the imported mesh.
    std::vector<Vec3> skinned;
    skin_mesh(body->skin, body->skeleton, bind_pose(body->skeleton), SkinningMethod::kLinearBlend, skinned);
    const Real height = compute_bounds(body->skin.mesh.positions).extent().maxCoeff();
    for (std::size_t v = 0; v < skinned.size(); ++v)
      ASSERT_LT((skinned[v] - body->skin.mesh.positions[v]).norm(), 1e-5f * height) << fact.file << " vertex " << v;
    // Each clip sampled at a channel's first key gives that key.
    for (const AnimationClip& clip : body->clips) {
      std::vector<JointTransform> local(body->skeleton.joint_count());
      for (const JointChannel& ch : clip.channels) {
        if (!ch.translation.empty()) {
          sample_local(clip, body->skeleton, ch.translation.times[0], WrapMode::kClamp, local);
          EXPECT_LT((local[static_cast<std::size_t>(ch.joint)].translation - ch.translation.values[0]).norm(), 1e-5f * height);
        }
        if (!ch.rotation.empty()) {
          sample_local(clip, body->skeleton, ch.rotation.times[0], WrapMode::kClamp, local);
          EXPECT_LT(local[static_cast<std::size_t>(ch.joint)].rotation.angularDistance(ch.rotation.values[0]), 1e-4f);
        }
      }
    }
  }
}

TEST(ImportRealData, HumanoidsStandUpright) {
  for (const char* f : {"khronos-gltf/CesiumMan/CesiumMan.glb", "assimp/X/BCN_Epileptic.X", "raylib/robot.glb",
                        "raylib/greenman.glb", "assimp-nonbsd/X/dwarf.x"}) {
    const std::filesystem::path file = test::data_file(f);
    if (file.empty()) GTEST_SKIP() << "shared data not found: " << test::data_dir() / f;
    Result<Body> body = io::load_body(file.string());
    ASSERT_TRUE(body.ok()) << body.message();
    const Vec3 extent = compute_bounds(body->skin.mesh.positions).extent();
    EXPECT_GT(extent.y(), extent.z()) << f << " must be taller than deep";
    EXPECT_GT(extent.y(), 0.5f * extent.x()) << f;
  }
  // CesiumMan is Z-up in its mesh; the root node's matrix stands it up (about 1.5 m).
  const std::filesystem::path cesium = test::data_file("khronos-gltf/CesiumMan/CesiumMan.glb");
  Result<Body> man = io::load_body(cesium.string());
  ASSERT_TRUE(man.ok());
  const Aabb b = compute_bounds(man->skin.mesh.positions);
  EXPECT_NEAR(b.extent().y(), 1.5f, 0.05f);
  EXPECT_NEAR(b.min.y(), 0.0f, 0.02f);
}

TEST(ImportRealData, ClipsAreSelectedByNameOrIndex) {
  CLOTHSIM_REQUIRE_DATA(file, "raylib/robot.glb");
  Result<Body> robot = io::load_body(file.string());
  ASSERT_TRUE(robot.ok());
  const std::int32_t walking = robot->find_clip("Robot_Walking");
  ASSERT_GE(walking, 0);
  EXPECT_EQ(robot->clips[static_cast<std::size_t>(walking)].name, "Robot_Walking");
  EXPECT_NEAR(robot->clips[static_cast<std::size_t>(walking)].duration, 0.958f, 1e-3f);
  EXPECT_EQ(robot->find_clip("Robot_Moonwalk"), -1);
  // The zero-duration clip of Testwuson samples to its keys.
  CLOTHSIM_REQUIRE_DATA(wuson_file, "assimp/X/Testwuson.X");
  Result<Body> wuson = io::load_body(wuson_file.string());
  ASSERT_TRUE(wuson.ok());
  const std::int32_t bind = wuson->find_clip("Wuson_Bind");
  ASSERT_GE(bind, 0);
  EXPECT_EQ(wuson->clips[static_cast<std::size_t>(bind)].duration, 0.0f);
  Pose a, b;
  sample_pose(wuson->clips[static_cast<std::size_t>(bind)], wuson->skeleton, 0, WrapMode::kLoop, a);
  sample_pose(wuson->clips[static_cast<std::size_t>(bind)], wuson->skeleton, 7.3f, WrapMode::kLoop, b);
  for (std::size_t j = 0; j < a.joints.size(); ++j) EXPECT_TRUE(a.joints[j].matrix().isApprox(b.joints[j].matrix(), 1e-5f));
}

TEST(ImportRealData, StaticBodiesGetOneRootJoint) {
  CLOTHSIM_REQUIRE_DATA(guy, "arcsim/guy.obj");
  io::ImportSettings s;
  s.up = io::UpAxis::kZ;
  Result<Body> body = io::load_body(guy.string(), s);
  ASSERT_TRUE(body.ok()) << body.message();
  EXPECT_EQ(body->skeleton.joint_count(), 1u);
  EXPECT_TRUE(has_warning(body->warnings, "static body"));
  EXPECT_NEAR(compute_bounds(body->skin.mesh.positions).extent().y(), 1.76f, 0.02f);  // Z-up in the file, Y-up here
  CLOTHSIM_REQUIRE_DATA(base, "makehuman/3dobjs/base.obj");
  io::ImportSettings mh;
  mh.units = io::Units::kDecimetres;
  mh.meshes = {"body"};
  Result<Body> makehuman = io::load_body(base.string(), mh);
  ASSERT_TRUE(makehuman.ok()) << makehuman.message();
  // 13380 positions in the file; assimp keeps vertices split at UV seams apart (harmless for a body).
  EXPECT_GE(makehuman->skin.mesh.positions.size(), 13380u);
  EXPECT_EQ(makehuman->skin.mesh.triangles.size(), 26756u);
  EXPECT_NEAR(compute_bounds(makehuman->skin.mesh.positions).extent().y(), 1.66f, 0.02f);
  mh.meshes = {"no-such-group"};
  EXPECT_FALSE(io::load_body(base.string(), mh).ok());
}

TEST(ImportRealData, GarmentsAreWeldedWithAMapBackToTheFile) {
  struct GarmentFact {
    const char* file;
    std::size_t raw_vertices;  // `v` lines: the welded particle count
    io::Units units;
  };
  for (const GarmentFact& g : {GarmentFact{"makehuman/clothes/male_casualsuit04/male_casualsuit04.obj", 1696, io::Units::kDecimetres},
                               GarmentFact{"diffavatar/tshirt.obj", 2799, io::Units::kCentimetres},
                               GarmentFact{"pbd/plane_30x30.obj", 961, io::Units::kMetres},
                               GarmentFact{"pbd/plane_50x50.obj", 2601, io::Units::kMetres}}) {
    const std::filesystem::path file = test::data_file(g.file);
    if (file.empty()) GTEST_SKIP() << "shared data not found: " << test::data_dir() / g.file;
    io::ImportSettings s;
    s.units = g.units;
    Result<io::ImportedGarment> garment = io::load_garment(file.string(), s);
    ASSERT_TRUE(garment.ok()) << garment.message();
    EXPECT_EQ(garment->mesh.vertex_count(), g.raw_vertices) << g.file;
    EXPECT_GT(garment->source_to_mesh.size(), g.raw_vertices);  // the file's render vertices
    for (std::uint32_t m : garment->source_to_mesh) ASSERT_LT(m, garment->mesh.vertex_count());
    EXPECT_TRUE(validate_mesh(garment->mesh).ok());
  }
}

TEST(Import, UnitsAxesWeldingAndColoursOfAProceduralObj) {
  // Two triangles sharing an edge, written with split vertices (as a UV seam would), coloured.
  const std::string obj =
      "v 0 0 0 1 0 0\nv 100 0 0 1 0 0\nv 0 0 100 0 0 1\nv 100 0 0 1 0 0\nv 100 0 100 0 1 0\nv 0 0 100 0 0 1\n"
      "f 1 2 3\nf 4 5 6\n";
  const std::filesystem::path file = temp_file("seam.obj", obj);
  io::ImportSettings s;
  s.units = io::Units::kCentimetres;
  s.up = io::UpAxis::kZ;
  Result<io::ImportedGarment> g = io::load_garment(file.string(), s);
  ASSERT_TRUE(g.ok()) << g.message();
  EXPECT_EQ(g->mesh.vertex_count(), 4u);  // the seam is welded
  EXPECT_EQ(g->mesh.triangle_count(), 2u);
  ASSERT_EQ(g->source_to_mesh.size(), 6u);
  EXPECT_EQ(g->source_to_mesh[1], g->source_to_mesh[3]);
  // cm → m, and the file's +Z becomes +Y: (0, 0, 100) cm → (0, 1, 0) m.
  const Vec3 p = g->mesh.positions[g->source_to_mesh[2]];
  EXPECT_LT((p - Vec3(0, 1, 0)).norm(), 1e-6f);
  ASSERT_EQ(g->mesh.colors.size(), 4u);
  EXPECT_NEAR(g->mesh.colors[g->source_to_mesh[2]].z(), 1.0f, 1e-6f);
  // The same bytes from memory give the same mesh.
  const std::string bytes = read_all(file);
  Result<io::ImportedGarment> m = io::load_garment_from_memory(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), "obj", s);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(hash_positions(g->mesh.positions), hash_positions(m->mesh.positions));
}

TEST(Import, BadFilesGetAClearErrorNamingTheFile) {
  std::mt19937 rng(3);
  std::string random(4096, '\0');
  for (char& c : random) c = static_cast<char>(rng() & 0xff);
  std::vector<std::filesystem::path> bad = {
      std::filesystem::temp_directory_path() / "clothsim_import_tests" / "does-not-exist.glb",
      temp_file("empty.obj", ""),
      temp_file("random.glb", random),
      temp_file("random.x", random),
      temp_file("random.fbx", random),
      temp_file("random.gltf", random),
      temp_file("random.obj", random),
      temp_file("random.dae", random),
      temp_file("nomesh.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}], "scene": 0})"),
      temp_file("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
      temp_file("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
      // assimp 5.2 never returns on a PLY header without end_header (found by fuzz_import).
      temp_file("no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                     "end_h eader\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
      temp_file("glued-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                        "property float z\nend_header\xf8\xcf 0 0\n1 0 0\n0 1 0\n"),
      // Fewer data lines than the header declares: assimp's triangulation asserts on what its PLY
      // loader makes of it (found by fuzz_import).
      temp_file("truncated-data.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\n 0 1 2\n"),
  };
  const std::filesystem::path cesium = test::data_file("khronos-gltf/CesiumMan/CesiumMan.glb");
  if (!cesium.empty()) bad.push_back(temp_file("truncated.glb", read_all(cesium).substr(0, 5000)));
  for (const std::filesystem::path& file : bad) {
    Result<Body> body = io::load_body(file.string());
    Result<io::ImportedGarment> garment = io::load_garment(file.string());
    const bool nan_garment_is_body_error = file.filename() == "nan.obj";
    EXPECT_FALSE(garment.ok()) << file;
    if (!nan_garment_is_body_error) {
      EXPECT_FALSE(body.ok()) << file;
    }
    for (const std::string& message : {body.message(), garment.message()}) {
      if (message.empty()) continue;
      EXPECT_NE(message.find(file.filename().string()), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
    }
  }
  // Truncated GLB: the header's length says so before assimp reads anything.
  if (!cesium.empty()) {
    const Result<Body> r = io::load_body((std::filesystem::temp_directory_path() / "clothsim_import_tests" / "truncated.glb").string());
    EXPECT_NE(r.message().find("truncated"), std::string::npos) << r.message();
  }
  EXPECT_FALSE(io::load_body_from_memory({}, "glb").ok());
}

// A body far taller than a person as read is a file in other units: dwarf.x in metres is 70.8 m
// tall, and diverged with no word of why. The warning names the likely units; given them, none.
TEST(Import, ABodyOfAnUnlikelySizeNamesTheLikelyUnits) {
  const auto body_of_height = [](Real height, io::ImportSettings settings = {}) {
    std::ostringstream obj;
    obj << "v 0 0 0\nv " << 0.2f * height << " 0 0\nv 0 " << height << " 0\nf 1 2 3\n";
    const std::string text = obj.str();
    return io::load_body_from_memory(std::vector<std::uint8_t>(text.begin(), text.end()), "obj", settings).value();
  };
  const auto units_warning = [](const Body& body) {
    for (const std::string& w : body.warnings)
      if (w.find("tall as read") != std::string::npos) return w;
    return std::string();
  };
  EXPECT_NE(units_warning(body_of_height(170)).find("likely in cm"), std::string::npos) << units_warning(body_of_height(170));
  EXPECT_NE(units_warning(body_of_height(1700)).find("likely in mm"), std::string::npos);
  EXPECT_NE(units_warning(body_of_height(17)).find("likely in dm"), std::string::npos);
  io::ImportSettings cm;
  cm.units = io::Units::kCentimetres;
  EXPECT_EQ(units_warning(body_of_height(170, cm)), "");
  EXPECT_NE(units_warning(body_of_height(1700, cm)).find("likely in mm"), std::string::npos) << "mm read as cm";
  for (Real metres : {0.3f, 1.7f, 4.5f}) EXPECT_EQ(units_warning(body_of_height(metres)), "") << metres;
}

// PLY data shorter than its header declares (assimp fills meshes by half) and an integer part too
// long for 64 bits (assimp's reader then grows memory without bound; found by fuzz_import) are
// refused before assimp reads them, while long fractions and binary files that hold their data
// still load.
TEST(Import, PlyDataIsCheckedBeforeAssimp) {
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const auto load = [](const std::string& text) {
    return io::load_garment_from_memory(std::vector<std::uint8_t>(text.begin(), text.end()), "ply");
  };
  const Result<io::ImportedGarment> good = load(header + "0 0 0\n1.00000000000000000000000001 0 0\n0 1 0\n3 0 1 2\n");
  ASSERT_TRUE(good.ok()) << good.message();
  EXPECT_EQ(good->mesh.triangles.size(), 1u);

  const Result<io::ImportedGarment> truncated = load(header + "0 0 0\n1 0 0\n0 1\n");
  EXPECT_NE(truncated.message().find("truncated"), std::string::npos) << truncated.message();
  const Result<io::ImportedGarment> overlong = load(header + "0 0 0\n55555555555555555555555553 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(overlong.message().find("integer digits"), std::string::npos) << overlong.message();

  std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::uint8_t count = 3;
  const std::int32_t ids[3] = {0, 1, 2};
  binary.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  binary.append(reinterpret_cast<const char*>(&count), 1);
  binary.append(reinterpret_cast<const char*>(ids), sizeof(ids));
  const Result<io::ImportedGarment> whole = load(binary);
  ASSERT_TRUE(whole.ok()) << whole.message();
  EXPECT_EQ(whole->mesh.triangles.size(), 1u);
  const Result<io::ImportedGarment> cut = load(binary.substr(0, binary.size() - 14));
  EXPECT_NE(cut.message().find("truncated"), std::string::npos) << cut.message();
}

// assimp's text .X reader never returns on a number whose integer part overflows 64 bits (found
// by fuzz_import); the same file with an ordinary number loads.
TEST(Import, OverlongNumbersInTextXAreRefusedBeforeAssimp) {
  const auto x_file = [](const std::string& number) {
    return "xof 0303txt 0032\nMesh m {\n 3;\n 0.0;0.0;0.0;,\n " + number + ";0.0;0.0;,\n 0.0;1.0;0.0;;\n 1;\n 3;0,1,2;;\n}\n";
  };
  const auto load = [](const std::string& text) {
    return io::load_garment_from_memory(std::vector<std::uint8_t>(text.begin(), text.end()), "x");
  };
  const Result<io::ImportedGarment> good = load(x_file("1.000000000000000000000001"));
  ASSERT_TRUE(good.ok()) << good.message();
  EXPECT_EQ(good->mesh.triangles.size(), 1u);
  const Result<io::ImportedGarment> overlong = load(x_file("4444444444444444444444444.0"));
  EXPECT_NE(overlong.message().find("integer digits"), std::string::npos) << overlong.message();
}

// assimp's Collada reader dereferences past an array whose count attribute or accessor disagrees
// with its data (found by fuzz_import), so both are checked first; a consistent file still loads.
TEST(Import, ColladaArraysAreCheckedBeforeAssimp) {
  const auto dae = [](const std::string& array_count, const std::string& accessor_count) {
    return R"(<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">)"
           R"(<library_geometries><geometry id="g"><mesh><source id="p"><float_array id="a" count=")" +
           array_count + R"(">0 0 0 1 0 0 0 1 0</float_array><technique_common><accessor source="#a" count=")" + accessor_count +
           R"(" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor>)"
           R"(</technique_common></source><vertices id="v"><input semantic="POSITION" source="#p"/></vertices>)"
           R"(<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles></mesh></geometry>)"
           R"(</library_geometries><library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node>)"
           R"(</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>)";
  };
  const auto load = [](const std::string& text) { return io::load_garment_from_memory(std::vector<std::uint8_t>(text.begin(), text.end()), "dae"); };
  const Result<io::ImportedGarment> good = load(dae("9", "3"));
  ASSERT_TRUE(good.ok()) << good.message();
  EXPECT_EQ(good->mesh.vertex_count(), 3u);
  const Result<io::ImportedGarment> empty_count = load(dae("0", "3"));
  EXPECT_NE(empty_count.message().find("declares 0 values and holds 9"), std::string::npos) << empty_count.message();
  const Result<io::ImportedGarment> past_end = load(dae("9", "4"));
  EXPECT_NE(past_end.message().find("reads past its 9 values"), std::string::npos) << past_end.message();
  std::string garbage = dae("9", "3");
  garbage.replace(garbage.find("<p>0 1 2</p>"), 12, "<p>0 1 \xff\xff 2</p>");
  const Result<io::ImportedGarment> bad_index = load(garbage);
  EXPECT_NE(bad_index.message().find("integer indices"), std::string::npos) << bad_index.message();
}

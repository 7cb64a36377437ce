// SPDX-License-Identifier: MIT
//
// clothsim-demo's command-line contract (docs/interfaces.md): exit codes and reasons.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <random>

#include "clothsim/clothsim.h"
#include "support/test_support.h"

namespace {

struct ProgramRun {
  int code = -1;
  std::string out, err;
};

// One folder per test: CTest runs the cases as parallel processes.
std::filesystem::path scratch() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "clothsim_demo_cli" /
                                    ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::create_directories(dir);
  return dir;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

ProgramRun demo(const std::string& args) {
  const std::filesystem::path out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  const std::string command = std::string("'") + CLOTHSIM_DEMO + "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  ProgramRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::filesystem::path write(const std::string& name, const std::string& bytes) {
  const std::filesystem::path p = scratch() / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

// The value of a top-level field of --stats-json as it is written ("name": value), or "" if absent.
std::string json_value(const std::string& json, const std::string& field) {
  const std::size_t at = json.find("\"" + field + "\":");
  if (at == std::string::npos) return "";
  const std::size_t from = json.find_first_not_of(' ', at + field.size() + 3);
  return json.substr(from, json.find_first_of(",\n}", from) - from);
}

double number(const std::string& json, const std::string& field) {
  const std::string v = json_value(json, field);
  return v.empty() ? -1.0 : std::stod(v);
}

void expect_bad_input(const ProgramRun& r, const std::string& what) {
  EXPECT_EQ(r.code, 2) << what << "\n" << r.err;
  std::string reason = r.err;
  while (!reason.empty() && reason.back() == '\n') reason.pop_back();
  EXPECT_FALSE(reason.empty()) << what << ": a reason on stderr";
  EXPECT_EQ(reason.find('\n'), std::string::npos) << what << ": one line, got\n" << r.err;
}

}  // namespace

TEST(DemoCli, DefaultSceneRunsAndSummarises) {
  const ProgramRun r = demo("--frames 20");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("time per frame"), std::string::npos) << r.out;
}

TEST(DemoCli, BadFlagsExitTwoWithAReason) {
  expect_bad_input(demo("--frames abc"), "--frames abc");
  expect_bad_input(demo("--scene nope"), "--scene nope");
  expect_bad_input(demo("--integrator nope"), "--integrator nope");
  expect_bad_input(demo("--wind 1,2"), "--wind 1,2");
  expect_bad_input(demo("--body-units furlong --scene character"), "--body-units furlong");
  expect_bad_input(demo("--no-such-flag"), "--no-such-flag");
}

// The shared scene options: the character wears what --garment says, and a flag the scene
// cannot use is refused, never ignored.
TEST(DemoCli, TheCharacterWearsTheGarmentAskedForAndOtherScenesRefuseOne) {
  const std::filesystem::path skirt = scratch() / "skirt.json", cape = scratch() / "cape.json";
  ASSERT_EQ(demo("--frames 5 --quiet --stats-json '" + skirt.string() + "'").code, 0);
  const ProgramRun r = demo("--scene character --garment cape --frames 5 --stats-json '" + cape.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("walking in a cape"), std::string::npos) << r.out;
  const auto vertices = [](const std::string& json) { return json.substr(json.find("\"vertices\""), 20); };
  EXPECT_NE(vertices(slurp(cape)), vertices(slurp(skirt)));
  expect_bad_input(demo("--scene s1-flag-32 --garment cape"), "a flag scene has no body to dress");
  EXPECT_NE(demo("--scene s1-flag-32 --garment cape").err.find("--garment"), std::string::npos);
  expect_bad_input(demo("--scene s3-legs --density 2"), "--density without a body");
  expect_bad_input(demo("--garment tube --garment-units cm"), "--garment-units of a built-in");
  expect_bad_input(demo("--scene s2-drape --body x.glb"), "--scene and --body");
  expect_bad_input(demo("--garment skirt --garment missing.obj --frames 5"), "an outfit's missing layer");
  expect_bad_input(demo("--body-rig rig.json --body-weights w.json"), "--body-rig without --body");
  expect_bad_input(demo("--body x.obj --body-rig rig.json"), "--body-rig without --body-weights");
  expect_bad_input(demo("--garment-skin binding"), "--garment-skin binding without a .mhclo");
  expect_bad_input(demo("--garment-skin nope"), "--garment-skin nope");
  expect_bad_input(demo("--body x.glb --clip-wrap sideways"), "--clip-wrap sideways");
  expect_bad_input(demo("--clip-wrap clamp"), "--clip-wrap on the character scene, which loops its own walk");
  expect_bad_input(demo("--clip-reference t.json"), "--clip-reference without --clip FILE");
  const std::filesystem::path mhclo = scratch() / "suit.mhclo";
  std::ofstream(mhclo) << "obj_file suit.obj\n";
  EXPECT_NE(demo("--garment '" + mhclo.string() + "'").err.find("--body-rig"), std::string::npos);
}

// --fit on a garment file: the mannequin's own cape written out, then fitted back and walked;
// the report lands in --stats-json. Built-ins and stray fit flags are refused.
TEST(DemoCli, FitPlacesAGarmentFileAndReportsIt) {
  const std::filesystem::path shirt = scratch() / "cape.obj", json = scratch() / "fit.json";
  ASSERT_EQ(demo("--garment cape --frames 1 --quiet --fitted-out '" + shirt.string() + "'").code, 0);
  const ProgramRun r = demo("--garment '" + shirt.string() + "' --fit --frames 5 --quiet --stats-json '" + json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(json);
  for (const char* field : {"\"fit\"", "\"seconds\"", "\"iterations\"", "\"inside_vertices\"", "\"max_depth_m\"",
                            "\"mean_gap_m\"", "\"max_stretch\"", "\"openings\"", "\"error_m\""})
    EXPECT_NE(text.find(field), std::string::npos) << field << "\n" << text;
  expect_bad_input(demo("--garment tube --fit"), "--fit on a built-in");
  expect_bad_input(demo("--fit-grading 1.5"), "--fit-grading without --fit");
}

// --sim-vertices: the character's t-shirt simulated as a mesh of about 400 vertices, the
// t-shirt itself drawn: render_vertices is the t-shirt's count, vertices the coarse mesh's.
TEST(DemoCli, SimVerticesSimulatesACoarseMeshAndDrawsTheGivenOne) {
  const std::filesystem::path fine = scratch() / "fine.json", coarse = scratch() / "coarse.json";
  ASSERT_EQ(demo("--garment tshirt --frames 3 --quiet --stats-json '" + fine.string() + "'").code, 0);
  const ProgramRun r = demo("--garment tshirt --sim-vertices 400 --frames 3 --quiet --stats-json '" + coarse.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string f = slurp(fine), c = slurp(coarse);
  EXPECT_EQ(number(c, "render_vertices"), number(f, "vertices"));
  EXPECT_EQ(number(f, "render_vertices"), number(f, "vertices"));
  EXPECT_NEAR(number(c, "vertices"), 400, 40);
  EXPECT_GE(number(c, "render_max_penetration_m"), 0);
  EXPECT_GE(number(c, "render_excess_penetration_m"), 0);
  EXPECT_LE(number(c, "render_excess_penetration_m"), number(c, "render_max_penetration_m"));
  EXPECT_EQ(f.find("render_max_penetration_m"), std::string::npos) << "only a drawn mesh has one";
  EXPECT_GT(number(c, "render"), 0) << "stage_us_mean.render: the drawing's own time";
  EXPECT_EQ(number(f, "render"), 0) << "nothing drawn on a simulated mesh";
  expect_bad_input(demo("--scene s1-flag-32 --sim-vertices 100"), "--sim-vertices without a body");
  expect_bad_input(demo("--garment tshirt --sim-vertices 3"), "--sim-vertices 3");
  ASSERT_EQ(demo("--garment tshirt --sim-vertices 400 --render-curved --frames 3 --quiet").code, 0);
  expect_bad_input(demo("--garment tshirt --render-curved"), "--render-curved without a simulated mesh to draw on");
  expect_bad_input(demo("--garment tshirt --render-keep-out"), "--render-keep-out without a simulated mesh to draw on");
}

// --render-detail F: the detail learned before the run (scene_facts say from how many frames, and
// how long it took); refused without a coarse mesh to draw on, or with a level switch.
TEST(DemoCli, RenderDetailLearnsBeforeTheRunAndNeedsSimVertices) {
  const std::filesystem::path stats = scratch() / "detail.json";
  const ProgramRun r = demo("--garment tshirt --sim-vertices 300 --render-detail 12 --frames 3 --quiet --stats-json '" + stats.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string j = slurp(stats);
  EXPECT_EQ(number(j, "render_detail_frames"), 12);
  EXPECT_GT(number(j, "render_detail_seconds"), 0);
  expect_bad_input(demo("--garment tshirt --render-detail 12"), "--render-detail without --sim-vertices");
  expect_bad_input(demo("--garment tshirt --sim-vertices 300 --lod-switch 2:0 --render-detail 12"), "--render-detail with --lod-switch");
  expect_bad_input(demo("--garment tshirt --sim-vertices 300 --render-detail 0"), "--render-detail 0");
}

// --lod-switch F:N: the skirt simulated as given, then at about N vertices from frame F on,
// drawn as given throughout; the export keeps the drawn mesh's vertex count across the switch.
TEST(DemoCli, LodSwitchSimulatesAnotherLevelFromItsFrameAndDrawsTheGarmentOnBoth) {
  const std::filesystem::path stats = scratch() / "lod.json", frames = scratch() / "lod";
  std::filesystem::create_directories(frames);
  const ProgramRun r = demo("--garment skirt --lod-switch 4:500 --frames 6 --quiet --stats-json '" + stats.string() + "' --export '" +
                            (frames / "f_%04d.obj").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string j = slurp(stats);
  EXPECT_EQ(number(j, "render_vertices"), number(j, "vertices"));
  EXPECT_NEAR(number(j, "lod_vertices"), 500, 50);
  EXPECT_EQ(number(j, "lod_switch_frame"), 4);
  const auto vertex_lines = [](const std::string& obj) {
    std::size_t n = 0;
    for (std::size_t at = obj.find("\nv "); at != std::string::npos; at = obj.find("\nv ", at + 1)) ++n;
    return double(n);
  };
  EXPECT_EQ(vertex_lines(slurp(frames / "f_0005.obj")), number(j, "vertices"));
  expect_bad_input(demo("--garment skirt --lod-switch 4"), "--lod-switch without a vertex count");
  expect_bad_input(demo("--garment skirt --lod-switch 0:500"), "--lod-switch at frame 0");
  expect_bad_input(demo("--garment skirt --lod-switch 4:3"), "--lod-switch to 3 vertices");
  expect_bad_input(demo("--scene s1-flag-32 --lod-switch 4:100"), "--lod-switch without a body");
}

// s4-pile has self-collision on; --no-self-collision turns it off, --self-collision on for any
// scene; both counts of crossing triangle pairs land in --stats-json.
TEST(DemoCli, SelfCollisionFlagsReachTheSettingsAndTheStats) {
  const std::filesystem::path on = scratch() / "pile-on.json", off = scratch() / "pile-off.json";
  ASSERT_EQ(demo("--scene s4-pile --frames 40 --quiet --stats-json '" + on.string() + "'").code, 0);
  ASSERT_EQ(demo("--scene s4-pile --frames 40 --quiet --no-self-collision --stats-json '" + off.string() + "'").code, 0);
  const std::string a = slurp(on), b = slurp(off);
  EXPECT_EQ(json_value(a, "self_collision"), "true") << a;
  EXPECT_EQ(json_value(b, "self_collision"), "false") << b;
  EXPECT_GT(number(b, "self_intersections_max"), 100);
  EXPECT_LT(number(a, "self_intersections_max") * 4, number(b, "self_intersections_max"));
  EXPECT_GE(number(a, "self_intersections_last"), 0);
  expect_bad_input(demo("--scene s4-pile --self-collision --no-self-collision"), "contradictory self-collision flags");
  expect_bad_input(demo("--self-thickness -1"), "a negative self-collision thickness");
  expect_bad_input(demo("--self-interval 0"), "a zero self-collision interval");
  expect_bad_input(demo("--self-clear-interval 0"), "a zero self-collision clear interval");
}

TEST(DemoCli, StatsJsonHasTheContractedFields) {
  const std::filesystem::path json = scratch() / "stats.json";
  const ProgramRun r = demo("--scene s3-legs --frames 30 --quiet --stats-json '" + json.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(json);
  for (const char* field : {"scene", "frames", "vertices", "tight_vertices", "loose_vertices", "control_points",
                            "sleeve_vertices", "springs", "proxies", "integrator", "substeps", "iterations",
                            "ms_per_frame_median", "ms_per_frame_p95", "max_strain", "peak_strain", "mean_strain",
                            "max_penetration_m", "max_body_penetration_m", "rms_velocity_last_frame", "nan", "warnings", "self_collision",
                            "self_intersections_max", "self_intersections_last"})
    EXPECT_NE(text.find(std::string("\"") + field + "\""), std::string::npos) << field;
  EXPECT_EQ(json_value(text, "max_body_penetration_m"), "null");  // s3-legs has proxies, no body
}

// The skirt in a 3 m/s wind on the character: the hand goes through it (README picture
// character-wind-3.png), which the proxies do not see and the body mesh does.
TEST(DemoCli, BodyPenetrationIsMeasuredAgainstTheBodyMesh) {
  const std::filesystem::path json = scratch() / "wind.json";
  ASSERT_EQ(demo("--wind 3,0,0 --frames 150 --quiet --stats-json '" + json.string() + "'").code, 0);
  const std::string text = slurp(json);
  EXPECT_GT(number(text, "max_body_penetration_m"), 0.005) << text;
  EXPECT_LT(number(text, "max_body_penetration_m"), 0.2) << text;
}

// The same run with the body's own surface as the collider: nothing inside the body mesh.
TEST(DemoCli, TheBodyColliderKeepsTheSkirtOutOfTheBodyMesh) {
  const std::filesystem::path json = scratch() / "wind-mesh.json";
  ASSERT_EQ(demo("--wind 3,0,0 --frames 150 --body-collider both --quiet --stats-json '" + json.string() + "'").code, 0);
  const std::string text = slurp(json);
  EXPECT_LE(number(text, "max_body_penetration_m"), 0.001) << text;
  EXPECT_EQ(json_value(text, "body_collider"), "\"both\"") << text;
  expect_bad_input(demo("--scene s1-flag-32 --body-collider mesh"), "--body-collider without a body");
  expect_bad_input(demo("--body-collider capsules"), "an unknown --body-collider");
}

// An outfit: the cape over the tube, nothing of the cape under the tube (300 frames: test_outfit).
TEST(DemoCli, AnOutfitKeepsTheCapeOverTheTube) {
  const std::filesystem::path json = scratch() / "outfit.json";
  ASSERT_EQ(demo("--garment tube --garment cape --frames 120 --quiet --stats-json '" + json.string() + "'").code, 0);
  const std::string text = slurp(json);
  EXPECT_EQ(number(text, "layer_penetrations_max"), 0.0) << text;
  EXPECT_NE(text.find("\"name\": \"cape\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"name\": \"tube\""), std::string::npos) << text;
  expect_bad_input(demo("--garment tube --garment cape --sim-vertices 300"), "--sim-vertices with an outfit");
}

// --fit on an outfit fits each garment file over the ones under it: the mannequin's tube and
// cape written out and fitted back start with nothing of the cape under the tube.
TEST(DemoCli, FittingAnOutfitFitsEachLayerOverTheOnesUnderIt) {
  const std::filesystem::path tube = scratch() / "fit-tube.obj", cape = scratch() / "fit-cape.obj", json = scratch() / "fit-outfit.json";
  ASSERT_EQ(demo("--garment tube --frames 1 --quiet --fitted-out '" + tube.string() + "'").code, 0);
  ASSERT_EQ(demo("--garment cape --frames 1 --quiet --fitted-out '" + cape.string() + "'").code, 0);
  ASSERT_EQ(demo("--garment '" + tube.string() + "' --garment '" + cape.string() + "' --fit --frames 12 --quiet --stats-json '" +
                 json.string() + "'")
                .code,
            0);
  const std::string text = slurp(json);
  EXPECT_EQ(number(text, "layer_penetrations_max"), 0.0) << text;
}

TEST(DemoCli, MalformedFilesExitTwoWithAOneLineReason) {
  std::mt19937 rng(11);
  std::string random(2048, '\0');
  for (char& c : random) c = static_cast<char>(rng() & 0xff);
  std::vector<std::filesystem::path> files = {scratch() / "missing.glb", write("empty.glb", ""), write("random.glb", random),
                                              write("random.x", random), write("random.fbx", random),
                                              write("nomesh.gltf", R"({"asset": {"version": "2.0"}})"),
                                              write("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")};
  const std::filesystem::path cesium = clothsim::test::data_file("khronos-gltf/CesiumMan/CesiumMan.glb");
  if (!cesium.empty()) files.push_back(write("truncated.glb", slurp(cesium).substr(0, 4000)));
  for (const std::filesystem::path& f : files) {
    expect_bad_input(demo("--info '" + f.string() + "'"), "--info " + f.filename().string());
    expect_bad_input(demo("--body '" + f.string() + "' --frames 5"), "--body " + f.filename().string());
  }
  if (!cesium.empty()) {
    expect_bad_input(demo("--body '" + cesium.string() + "' --clip 7 --frames 5"), "clip index out of range");
    expect_bad_input(demo("--body '" + cesium.string() + "' --clip dance --frames 5"), "clip name unknown");
    expect_bad_input(demo("--body '" + cesium.string() + "' --garment '" + files[6].string() + "' --frames 5"), "NaN garment");
  }
}

TEST(DemoCli, InfoReportsTheDwarfsMissingTicksPerSecond) {
  CLOTHSIM_REQUIRE_DATA(dwarf, "assimp-nonbsd/X/dwarf.x");
  const ProgramRun r = demo("--info '" + dwarf.string() + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"joints\""), std::string::npos);
  EXPECT_NE(r.out.find("\"weighted_bones\": 40"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"duration_s\": 2.2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ticks per second"), std::string::npos) << r.out;
}

TEST(DemoCli, ExportsAGlbThatAssimpReadsBackAndAnObjSequence) {
  const std::filesystem::path glb = scratch() / "skirt.glb";
  ProgramRun r = demo("--frames 12 --quiet --export '" + glb.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  clothsim::Result<clothsim::io::ImportInfo> info = clothsim::io::inspect(glb.string());
  ASSERT_TRUE(info.ok()) << info.message();
  EXPECT_EQ(info->meshes.size(), 12u);  // one node and mesh per frame
  ASSERT_EQ(info->clips.size(), 1u);
  EXPECT_NEAR(info->clips[0].duration_s, 11.0 / 60.0, 1e-3);
  EXPECT_EQ(info->meshes[0].vertices, 1008u);
  const std::filesystem::path objs = scratch() / "frames";
  r = demo("--frames 5 --quiet --export '" + (objs / "frame_%04d.obj").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  clothsim::Result<clothsim::io::ImportedGarment> last = clothsim::io::load_garment((objs / "frame_0004.obj").string());
  ASSERT_TRUE(last.ok()) << last.message();
  EXPECT_EQ(last->mesh.vertex_count(), 1008u);
  expect_bad_input(demo("--frames 5 --export out.txt"), "--export out.txt");
}

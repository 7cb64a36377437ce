// SPDX-License-Identifier: MIT
#include "export.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace clothsim::demo {

namespace {

void append(std::vector<std::uint8_t>& bin, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  bin.insert(bin.end(), p, p + bytes);
  while (bin.size() % 4 != 0) bin.push_back(0);
}

Status write_glb(const Recording& r, const std::string& path) {
  using nlohmann::json;
  std::vector<std::uint8_t> bin;
  json gltf;
  gltf["asset"] = {{"version", "2.0"}, {"generator", std::string("clothsim ") + version_string()}};
  json buffer_views = json::array(), accessors = json::array(), meshes = json::array(), nodes = json::array();
  const auto view = [&](std::size_t offset, std::size_t length, int target) {
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (target != 0) v["target"] = target;
    buffer_views.push_back(v);
    return buffer_views.size() - 1;
  };
  // Indices, shared by every frame's mesh.
  std::vector<std::uint32_t> indices;
  for (const Triangle& t : r.triangles) indices.insert(indices.end(), {t.v[0], t.v[1], t.v[2]});
  std::size_t offset = bin.size();
  append(bin, indices.data(), indices.size() * 4);
  accessors.push_back({{"bufferView", view(offset, indices.size() * 4, 34963)}, {"componentType", 5125}, {"count", indices.size()}, {"type", "SCALAR"}});
  const std::size_t index_accessor = accessors.size() - 1;
  const std::size_t frames = r.positions.size();
  json scene_nodes = json::array();
  for (std::size_t f = 0; f < frames; ++f) {
    const std::vector<Vec3>& x = r.positions[f];
    const Aabb box = compute_bounds(x);
    offset = bin.size();
    append(bin, x.data(), x.size() * sizeof(Vec3));
    accessors.push_back({{"bufferView", view(offset, x.size() * sizeof(Vec3), 34962)}, {"componentType", 5126}, {"count", x.size()},
                         {"type", "VEC3"}, {"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}}});
    const std::size_t position_accessor = accessors.size() - 1;
    offset = bin.size();
    append(bin, r.normals[f].data(), r.normals[f].size() * sizeof(Vec3));
    accessors.push_back({{"bufferView", view(offset, r.normals[f].size() * sizeof(Vec3), 34962)}, {"componentType", 5126},
                         {"count", r.normals[f].size()}, {"type", "VEC3"}});
    meshes.push_back({{"name", "frame" + std::to_string(f)},
                      {"primitives", {{{"attributes", {{"POSITION", position_accessor}, {"NORMAL", accessors.size() - 1}}},
                                       {"indices", index_accessor}, {"mode", 4}}}}});
    nodes.push_back({{"name", "frame" + std::to_string(f)}, {"mesh", f}, {"scale", {f == 0 ? 1 : 0, f == 0 ? 1 : 0, f == 0 ? 1 : 0}}});
    scene_nodes.push_back(f);
  }
  // One step animation: node f is scaled 1 during frame f and 0 otherwise.
  std::vector<float> times(frames);
  for (std::size_t f = 0; f < frames; ++f) times[f] = static_cast<float>(double(f) / r.fps);
  offset = bin.size();
  append(bin, times.data(), times.size() * 4);
  accessors.push_back({{"bufferView", view(offset, times.size() * 4, 0)}, {"componentType", 5126}, {"count", frames}, {"type", "SCALAR"},
                       {"min", {times.front()}}, {"max", {times.back()}}});
  const std::size_t time_accessor = accessors.size() - 1;
  json samplers = json::array(), channels = json::array();
  std::vector<float> scales(frames * 3);
  for (std::size_t f = 0; f < frames; ++f) {
    std::fill(scales.begin(), scales.end(), 0.0f);
    scales[f * 3] = scales[f * 3 + 1] = scales[f * 3 + 2] = 1.0f;
    offset = bin.size();
    append(bin, scales.data(), scales.size() * 4);
    accessors.push_back({{"bufferView", view(offset, scales.size() * 4, 0)}, {"componentType", 5126}, {"count", frames}, {"type", "VEC3"}});
    samplers.push_back({{"input", time_accessor}, {"output", accessors.size() - 1}, {"interpolation", "STEP"}});
    channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", f}, {"path", "scale"}}}});
  }
  gltf["buffers"] = {{{"byteLength", bin.size()}}};
  gltf["bufferViews"] = buffer_views;
  gltf["accessors"] = accessors;
  gltf["meshes"] = meshes;
  gltf["nodes"] = nodes;
  gltf["scenes"] = {{{"nodes", scene_nodes}}};
  gltf["scene"] = 0;
  gltf["animations"] = {{{"name", "cloth"}, {"samplers", samplers}, {"channels", channels}}};
  std::string text = gltf.dump();
  while (text.size() % 4 != 0) text.push_back(' ');
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(ErrorCode::kIoError, "cannot write '" + path + "'");
  const auto u32 = [&](std::uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);  // "glTF"
  u32(2);
  u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  u32(static_cast<std::uint32_t>(text.size()));
  u32(0x4E4F534A);  // "JSON"
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  u32(static_cast<std::uint32_t>(bin.size()));
  u32(0x004E4942);  // "BIN\0"
  out.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  if (!out) return make_error(ErrorCode::kIoError, "write error on '" + path + "'");
  return {};
}

Status write_obj_sequence(const Recording& r, const std::string& pattern) {
  for (std::size_t f = 0; f < r.positions.size(); ++f) {
    char name[4096];
    std::snprintf(name, sizeof name, pattern.c_str(), static_cast<int>(f));
    const std::filesystem::path path(name);
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    std::ofstream out(path);
    if (!out) return make_error(ErrorCode::kIoError, "cannot write '" + path.string() + "'");
    out << "# clothsim frame " << f << "\n";
    for (const Vec3& p : r.positions[f]) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    for (const Vec3& n : r.normals[f]) out << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
    for (const Triangle& t : r.triangles)
      out << "f " << t.v[0] + 1 << "//" << t.v[0] + 1 << ' ' << t.v[1] + 1 << "//" << t.v[1] + 1 << ' ' << t.v[2] + 1 << "//" << t.v[2] + 1 << '\n';
  }
  return {};
}

}  // namespace

Status export_recording(const Recording& recording, const std::string& target) {
  if (recording.positions.empty()) return make_error(ErrorCode::kInvalidArgument, "nothing to export");
  const std::string lower = [&] {
    std::string s = target;
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  }();
  if (lower.size() > 4 && lower.compare(lower.size() - 4, 4, ".glb") == 0) return write_glb(recording, target);
  if (lower.size() > 4 && lower.compare(lower.size() - 4, 4, ".obj") == 0 && target.find('%') != std::string::npos)
    return write_obj_sequence(recording, target);
  return make_error(ErrorCode::kInvalidArgument, "--export needs FILE.glb or a pattern like DIR/frame_%04d.obj, got '" + target + "'");
}

}  // namespace clothsim::demo

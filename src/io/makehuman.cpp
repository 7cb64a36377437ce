// SPDX-License-Identifier: MIT
//
// MakeHuman / MPFB2 assets: raw-order OBJ, rigs, weights, poses and `.mhclo` bindings. No assimp
// here: these formats are plain text and JSON, and the raw vertex order is the point.
#include "clothsim/io/makehuman.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include "clothsim/body_surface.h"
#include "clothsim/skeleton.h"
#include "detail/text.h"

namespace clothsim::io {

namespace {

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// The file name up to its first dot; MPFB2's "rig.cmu_mb.json" and MakeHuman's "cmu_mb.mhskel"
// both give the rig's name, cmu_mb.
std::string file_stem(const std::string& path) {
  std::string name = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  if (name.rfind("rig.", 0) == 0) name.erase(0, 4);
  return name.substr(0, name.find('.'));
}

// For each raw mesh vertex, its body vertex, or ~0u outside the skin group.
std::vector<std::uint32_t> mesh_to_body(const std::vector<std::uint32_t>& body_to_mesh, std::size_t mesh_vertices) {
  std::vector<std::uint32_t> out(mesh_vertices, ~0u);
  for (std::size_t v = 0; v < body_to_mesh.size(); ++v) out[body_to_mesh[v]] = static_cast<std::uint32_t>(v);
  return out;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// nlohmann's accessors throw on a value of the wrong type; clothsim never throws, so a file
// that trips one is a parse error like any other.
template <class Read>
auto without_exceptions(const std::string& path, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const nlohmann::json::exception& e) {
    return detail::file_error(path, ErrorCode::kParseError, std::string("unexpected JSON content: ") + e.what());
  }
}

Result<nlohmann::json> read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return detail::file_error(path, ErrorCode::kIoError, "cannot open the file (missing or unreadable)");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return detail::file_error(path, ErrorCode::kParseError, "not valid JSON");
  if (!j.is_object())
    return detail::file_error(path, ErrorCode::kParseError, "expected a JSON object at the top level");
  return j;
}

bool json_vec3(const nlohmann::json& j, Vec3& out) {
  if (!j.is_array() || j.size() != 3) return false;
  for (int k = 0; k < 3; ++k) {
    if (!j[static_cast<std::size_t>(k)].is_number()) return false;
    out[k] = j[static_cast<std::size_t>(k)].get<Real>();
    if (!std::isfinite(out[k])) return false;
  }
  return true;
}

// Blender's frame (+Z up, −Y forward) and the canonical one (+Y up): (x, y, z)_blender = (x, −z, y).
Vec3 to_blender(const Vec3& p) { return Vec3(p.x(), -p.z(), p.y()); }
Mat3 blender_to_canonical() {
  Mat3 c;
  c << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return c;
}

// A bone's rest rotation as Blender builds it from its direction and roll (vec_roll_to_mat3): the
// shortest rotation taking +Y onto the bone, then the roll about the bone. In Blender's frame.
Mat3 bone_rotation_blender(const Vec3& direction, Real roll) {
  const Vec3 n = direction.normalized();
  const Real x = n.x(), y = n.y(), z = n.z();
  Mat3 b = Mat3::Identity();
  const Real theta = 1 + y;
  if (theta > Real(1e-6)) {
    b.col(0) = Vec3(1 - x * x / theta, -x, -x * z / theta);
    b.col(1) = n;
    b.col(2) = Vec3(-x * z / theta, -z, 1 - z * z / theta);
  } else {  // pointing along −Y
    b.col(0) = Vec3(-1, 0, 0);
    b.col(1) = Vec3(0, -1, 0);
  }
  return Eigen::AngleAxis<Real>(roll, n).toRotationMatrix() * b;
}

struct BoneSpec {
  std::string name, parent;
  Vec3 head = Vec3::Zero(), tail = Vec3::Zero();  // canonical frame
  Real roll = 0;
};

// Parents first; a bone whose parent is unknown is an error.
Result<Skeleton> skeleton_from_bones(std::vector<BoneSpec> bones, const std::string& file) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < bones.size(); ++i) index[bones[i].name] = i;
  for (const BoneSpec& b : bones)
    if (!b.parent.empty() && index.count(b.parent) == 0)
      return detail::file_error(file, ErrorCode::kParseError,
                                "bone '" + b.name + "' has an unknown parent '" + b.parent + "'");
  Skeleton skeleton;
  std::vector<char> placed(bones.size(), 0);
  std::vector<Transform> model;
  const Mat3 c = blender_to_canonical();
  for (std::size_t round = 0; round < bones.size() && skeleton.joint_count() < bones.size(); ++round) {
    for (std::size_t i = 0; i < bones.size(); ++i) {
      if (placed[i]) continue;
      const BoneSpec& b = bones[i];
      const std::int32_t parent = b.parent.empty() ? -1 : skeleton.find(b.parent);
      if (!b.parent.empty() && parent < 0) continue;
      const Vec3 dir = to_blender(b.tail - b.head);
      if (!(dir.norm() > Real(1e-9)))
        return detail::file_error(file, ErrorCode::kParseError, "bone '" + b.name + "' has no length");
      Transform m = Transform::Identity();
      m.linear() = c * bone_rotation_blender(dir, b.roll);
      m.translation() = b.head;
      const Transform local = parent < 0 ? m : Transform(model[static_cast<std::size_t>(parent)].inverse() * m);
      skeleton.add_joint(b.name, parent, decompose(local), m.inverse());
      model.push_back(m);
      placed[i] = 1;
    }
  }
  if (skeleton.joint_count() != bones.size())
    return detail::file_error(file, ErrorCode::kParseError, "the bones' parents form a cycle");
  if (Status s = validate_skeleton(skeleton); !s) return detail::file_error(file, ErrorCode::kParseError, s.message());
  return skeleton;
}

Vec3 mean_of(const RawObj& mesh, const std::vector<std::uint32_t>& vertices) {
  Vec3 sum = Vec3::Zero();
  for (std::uint32_t v : vertices) sum += mesh.positions[v];
  return sum / Real(vertices.size());
}

// MPFB2 rig.*.json: per bone {head, tail: {strategy, cube_name | vertex_indices | vertex_index,
// default_position}, parent, roll}.
Result<Skeleton> read_mpfb_rig(const std::string& path, const RawObj& mesh, std::vector<std::string>& warnings) {
  Result<nlohmann::json> json = read_json(path);
  if (!json) return json.error();
  std::vector<BoneSpec> bones;
  std::size_t fallbacks = 0;
  for (const auto& [name, bone] : json->items()) {
    if (!bone.is_object())
      return detail::file_error(path, ErrorCode::kParseError, "bone '" + name + "' is not an object");
    BoneSpec spec;
    spec.name = name;
    if (bone.contains("parent") && bone["parent"].is_string()) spec.parent = bone["parent"].get<std::string>();
    if (bone.contains("roll") && bone["roll"].is_number()) spec.roll = bone["roll"].get<Real>();
    for (const char* end : {"head", "tail"}) {
      if (!bone.contains(end) || !bone[end].is_object())
        return detail::file_error(path, ErrorCode::kParseError, "bone '" + name + "' has no " + end);
      const nlohmann::json& e = bone[end];
      std::vector<std::uint32_t> vertices;
      const std::string strategy = e.value("strategy", "");
      if (strategy == "CUBE" && e.contains("cube_name") && e["cube_name"].is_string()) {
        vertices = mesh.group_vertices(e["cube_name"].get<std::string>());
      } else if (e.contains("vertex_indices") && e["vertex_indices"].is_array()) {
        for (const auto& v : e["vertex_indices"])
          if (v.is_number_unsigned() && v.get<std::uint64_t>() < mesh.positions.size())
            vertices.push_back(v.get<std::uint32_t>());
      } else if (e.contains("vertex_index") && e["vertex_index"].is_number_unsigned() &&
                 e["vertex_index"].get<std::uint64_t>() < mesh.positions.size()) {
        vertices.push_back(e["vertex_index"].get<std::uint32_t>());
      }
      Vec3 p;
      if (!vertices.empty()) {
        p = mean_of(mesh, vertices);
      } else {
        // Blender metres, +Z up: what MPFB2 computed on the default body.
        Vec3 b;
        if (!e.contains("default_position") || !json_vec3(e["default_position"], b))
          return detail::file_error(path, ErrorCode::kParseError,
                                    "bone '" + name + "' " + end + ": no vertices on the mesh and no default_position");
        p = Vec3(b.x(), b.z(), -b.y());
        ++fallbacks;
      }
      (std::string(end) == "head" ? spec.head : spec.tail) = p;
    }
    bones.push_back(spec);
  }
  if (fallbacks > 0)
    warnings.push_back(std::to_string(fallbacks) +
                       " joint ends not found on the mesh: placed at the rig's default_position");
  return skeleton_from_bones(std::move(bones), path);
}

// MakeHuman .mhskel: {joints: {name: [vertex, ...]}, bones: {name: {head, tail: joint name,
// parent, roll}}}.
Result<Skeleton> read_mhskel(const std::string& path, const RawObj& mesh) {
  Result<nlohmann::json> json = read_json(path);
  if (!json) return json.error();
  if (!json->contains("joints") || !(*json)["joints"].is_object() || !json->contains("bones") ||
      !(*json)["bones"].is_object())
    return detail::file_error(path, ErrorCode::kParseError, "a .mhskel needs 'joints' and 'bones' objects");
  std::map<std::string, Vec3> joints;
  for (const auto& [name, list] : (*json)["joints"].items()) {
    std::vector<std::uint32_t> vertices;
    if (list.is_array())
      for (const auto& v : list)
        if (v.is_number_unsigned() && v.get<std::uint64_t>() < mesh.positions.size())
          vertices.push_back(v.get<std::uint32_t>());
    if (vertices.empty())
      return detail::file_error(path, ErrorCode::kParseError, "joint '" + name + "' names no vertex of the mesh");
    joints[name] = mean_of(mesh, vertices);
  }
  std::vector<BoneSpec> bones;
  for (const auto& [name, bone] : (*json)["bones"].items()) {
    BoneSpec spec;
    spec.name = name;
    if (bone.contains("parent") && bone["parent"].is_string()) spec.parent = bone["parent"].get<std::string>();
    if (bone.contains("roll") && bone["roll"].is_number()) spec.roll = bone["roll"].get<Real>();
    const std::string head = bone.value("head", ""), tail = bone.value("tail", "");
    if (joints.count(head) == 0 || joints.count(tail) == 0)
      return detail::file_error(path, ErrorCode::kParseError, "bone '" + name + "' names an unknown joint");
    spec.head = joints[head];
    spec.tail = joints[tail];
    bones.push_back(spec);
  }
  return skeleton_from_bones(std::move(bones), path);
}

// {weights: {bone: [[vertex, weight], ...]}} (MPFB2 .json and MakeHuman .mhw alike).
Result<std::vector<SkinWeights>> read_weights(const std::string& path, const Skeleton& skeleton,
                                              std::size_t vertex_count, std::vector<std::string>& warnings) {
  Result<nlohmann::json> json = read_json(path);
  if (!json) return json.error();
  if (!json->contains("weights") || !(*json)["weights"].is_object())
    return detail::file_error(path, ErrorCode::kParseError, "no 'weights' object");
  std::vector<std::vector<std::pair<std::uint16_t, Real>>> influences(vertex_count);
  std::vector<std::string> unknown;
  std::size_t out_of_range = 0;
  for (const auto& [bone, list] : (*json)["weights"].items()) {
    const std::int32_t joint = skeleton.find(bone);
    if (joint < 0) {
      unknown.push_back(bone);
      continue;
    }
    if (!list.is_array())
      return detail::file_error(path, ErrorCode::kParseError, "weights of '" + bone + "' are not a list");
    for (const auto& pair : list) {
      if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_unsigned() || !pair[1].is_number())
        return detail::file_error(path, ErrorCode::kParseError,
                                  "weights of '" + bone + "' must be [vertex, weight] pairs");
      const std::uint64_t v = pair[0].get<std::uint64_t>();
      const Real w = pair[1].get<Real>();
      if (v >= vertex_count) {
        ++out_of_range;
        continue;
      }
      if (!std::isfinite(w))
        return detail::file_error(path, ErrorCode::kParseError, "a weight of '" + bone + "' is not finite");
      if (w > 0) influences[v].push_back({static_cast<std::uint16_t>(joint), w});
    }
  }
  if (!unknown.empty())
    warnings.push_back(std::to_string(unknown.size()) + " weight groups name no bone of the rig (ignored), e.g. '" +
                       unknown[0] + "'");
  if (out_of_range > 0)
    warnings.push_back(std::to_string(out_of_range) + " weights index vertices beyond the mesh (ignored)");
  std::vector<SkinWeights> out(vertex_count);
  std::vector<std::uint16_t> j;
  std::vector<Real> w;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    j.clear();
    w.clear();
    for (const auto& [joint, weight] : influences[v]) {
      j.push_back(joint);
      w.push_back(weight);
    }
    out[v] = make_skin_weights(j.data(), w.data(), j.size(), 0);
  }
  return out;
}

}  // namespace

Result<RiggedBody> load_rigged_body(const std::string& mesh_path, const std::string& rig_path,
                                    const std::string& weights_path, const RiggedBodySettings& settings) {
  RiggedBody out;
  Result<RawObj> mesh = read_obj(mesh_path, settings.import);
  if (!mesh) return mesh.error();
  out.mesh = std::move(mesh.value());
  std::vector<std::string> warnings;
  Result<Skeleton> skeleton = without_exceptions(rig_path, [&] {
    return ends_with(rig_path, ".mhskel") ? read_mhskel(rig_path, out.mesh)
                                          : read_mpfb_rig(rig_path, out.mesh, warnings);
  });
  if (!skeleton) return skeleton.error();
  Result<std::vector<SkinWeights>> weights = without_exceptions(
      weights_path, [&] { return read_weights(weights_path, skeleton.value(), out.mesh.positions.size(), warnings); });
  if (!weights) return weights.error();
  out.mesh_weights = std::move(weights.value());
  out.rig_name = file_stem(rig_path);

  // The skin group, renumbered in raw order.
  const std::int32_t group = out.mesh.find_group(settings.skin_group);
  if (group < 0)
    return detail::file_error(mesh_path, ErrorCode::kInvalidArgument,
                              "no group '" + settings.skin_group + "' in the mesh");
  out.body_to_mesh = out.mesh.group_vertices(settings.skin_group);
  const std::vector<std::uint32_t> to_body = mesh_to_body(out.body_to_mesh, out.mesh.positions.size());
  Body& body = out.body;
  for (std::uint32_t raw : out.body_to_mesh) {
    body.skin.mesh.positions.push_back(out.mesh.positions[raw]);
    body.skin.weights.push_back(out.mesh_weights[raw]);
  }
  for (std::size_t t = 0; t < out.mesh.triangles.size(); ++t) {
    if (out.mesh.triangle_group[t] != static_cast<std::uint32_t>(group)) continue;
    const Triangle& tri = out.mesh.triangles[t];
    body.skin.mesh.triangles.push_back({{to_body[tri.v[0]], to_body[tri.v[1]], to_body[tri.v[2]]}});
  }
  body.skeleton = std::move(skeleton.value());
  body.mesh_names.push_back(settings.skin_group);
  body.source_mesh.assign(body.skin.mesh.positions.size(), 0);
  body.warnings = std::move(warnings);
  if (Status s = validate_body(body); !s)
    return detail::file_error(mesh_path, ErrorCode::kParseError, "the rigged body is invalid: " + s.message());
  return out;
}

Result<std::vector<JointTransform>> load_mpfb_pose(const std::string& path, const Skeleton& skeleton,
                                                   std::vector<std::string>* unknown) {
  Result<nlohmann::json> json = read_json(path);
  if (!json) return json.error();
  std::vector<JointTransform> local = skeleton.rest_local;
  if (json->contains("bone_rotations") && (*json)["bone_rotations"].is_object()) {
    for (const auto& [bone, angles] : (*json)["bone_rotations"].items()) {
      const std::int32_t j = skeleton.find(bone);
      Vec3 e;
      if (!json_vec3(angles, e))
        return detail::file_error(path, ErrorCode::kParseError,
                                  "rotation of '" + bone + "' needs three finite numbers");
      if (j < 0) {
        if (unknown) unknown->push_back(bone);
        continue;
      }
      // Blender's XYZ Euler: X first, then Y, then Z, in the bone's rest frame.
      const Quat r = Quat(Eigen::AngleAxis<Real>(e.z(), Vec3::UnitZ())) *
                     Quat(Eigen::AngleAxis<Real>(e.y(), Vec3::UnitY())) *
                     Quat(Eigen::AngleAxis<Real>(e.x(), Vec3::UnitX()));
      local[static_cast<std::size_t>(j)].rotation = (local[static_cast<std::size_t>(j)].rotation * r).normalized();
    }
  }
  if (json->contains("bone_translations") && (*json)["bone_translations"].is_object()) {
    for (const auto& [bone, offset] : (*json)["bone_translations"].items()) {
      const std::int32_t j = skeleton.find(bone);
      Vec3 t;
      if (!json_vec3(offset, t))
        return detail::file_error(path, ErrorCode::kParseError,
                                  "translation of '" + bone + "' needs three finite numbers");
      if (j < 0) {
        if (unknown) unknown->push_back(bone);
        continue;
      }
      const JointTransform& rest = skeleton.rest_local[static_cast<std::size_t>(j)];
      local[static_cast<std::size_t>(j)].translation +=
          rest.rotation * t;  // Blender's location is in the bone's rest frame
    }
  }
  return local;
}

Result<MhcloGarment> load_mhclo(const std::string& path, const RiggedBody& body, const MhcloSettings& settings) {
  std::ifstream in(path);
  if (!in) return detail::file_error(path, ErrorCode::kIoError, "cannot open the file (missing or unreadable)");
  MhcloGarment out;
  std::string obj_file;
  // Per axis: the two reference vertices and the reference length.
  struct AxisScale {
    std::uint32_t a = 0, b = 0;
    Real ref = 0;
    bool given = false;
  };
  std::array<AxisScale, 3> scales;
  std::vector<Vec3> offsets;
  std::vector<long> deleted;
  enum class Section { kHeader, kVerts, kDelete } section = Section::kHeader;
  const std::size_t n_mesh = body.mesh.positions.size();
  std::string line;
  std::size_t line_number = 0;
  const auto at_line = [&](const std::string& what) { return detail::line_error(path, line_number, what); };
  while (std::getline(in, line)) {
    ++line_number;
    const std::vector<std::string> t = detail::split_words(line);
    if (t.empty() || t[0][0] == '#') continue;
    const bool numeric = (std::isdigit(static_cast<unsigned char>(t[0][0])) != 0) || t[0][0] == '-';
    if (section == Section::kVerts && numeric) {
      std::array<std::uint32_t, 3> ref{};
      Vec3 w(1, 0, 0), d = Vec3::Zero();
      long index[3] = {0, 0, 0};
      if (t.size() == 1) {
        if (!detail::parse_index(t[0], index[0])) return at_line("bad vertex index");
        index[1] = index[2] = index[0];
      } else if (t.size() == 9) {
        for (int k = 0; k < 3; ++k)
          if (!detail::parse_index(t[static_cast<std::size_t>(k)], index[k])) return at_line("bad vertex index");
        for (int k = 0; k < 3; ++k)
          if (!detail::parse_real(t[static_cast<std::size_t>(3 + k)], w[k]) ||
              !detail::parse_real(t[static_cast<std::size_t>(6 + k)], d[k]))
            return at_line("bad weight or offset");
      } else {
        return at_line("a binding is 'i1 i2 i3 w1 w2 w3 dx dy dz' or one vertex index");
      }
      for (int k = 0; k < 3; ++k) {
        if (index[k] < 0 || static_cast<std::size_t>(index[k]) >= n_mesh)
          return at_line("vertex " + std::to_string(index[k]) + " is not in the body mesh (" + std::to_string(n_mesh) +
                         " vertices; the binding needs the mesh with its helpers)");
        ref[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(index[k]);
      }
      out.references.push_back(ref);
      out.reference_weights.push_back(w);
      offsets.push_back(d);
      continue;
    }
    if (section == Section::kDelete && numeric) {
      for (std::size_t k = 0; k < t.size(); ++k) {
        long a = 0, b = 0;
        if (!detail::parse_index(t[k], a) || a < 0) return at_line("bad delete_verts entry '" + t[k] + "'");
        b = a;
        if (k + 2 < t.size() && t[k + 1] == "-") {
          if (!detail::parse_index(t[k + 2], b) || b < a) return at_line("bad delete_verts range");
          k += 2;
        }
        for (long v = a; v <= b && v < static_cast<long>(n_mesh); ++v) deleted.push_back(v);
      }
      continue;
    }
    section = Section::kHeader;
    const std::string& key = t[0];
    if (key == "verts") {
      section = Section::kVerts;
    } else if (key == "delete_verts") {
      section = Section::kDelete;
    } else if (key == "obj_file" && t.size() >= 2) {
      obj_file = line.substr(line.find("obj_file") + 9);
      obj_file.erase(obj_file.find_last_not_of(" \t\r") + 1);
    } else if (key == "name" && t.size() >= 2) {
      out.name = t[1];
    } else if (key == "z_depth" && t.size() >= 2) {
      out.z_depth = std::atoi(t[1].c_str());
    } else if ((key == "x_scale" || key == "y_scale" || key == "z_scale") && t.size() >= 4) {
      AxisScale& s = scales[static_cast<std::size_t>(key[0] - 'x')];
      long a = 0, b = 0;
      if (!detail::parse_index(t[1], a) || !detail::parse_index(t[2], b) || !detail::parse_real(t[3], s.ref) || a < 0 ||
          b < 0 || static_cast<std::size_t>(a) >= n_mesh || static_cast<std::size_t>(b) >= n_mesh || !(s.ref > 0))
        return at_line("bad " + key + " line");
      s.a = static_cast<std::uint32_t>(a);
      s.b = static_cast<std::uint32_t>(b);
      s.given = true;
    }
  }
  if (obj_file.empty()) return detail::file_error(path, ErrorCode::kParseError, "no obj_file line");
  if (out.references.empty())
    return detail::file_error(path, ErrorCode::kParseError, "no vertex bindings (verts section)");

  // The garment's faces, in the order of its own `v` lines (the bindings' order).
  Result<RawObj> garment = read_obj(directory_of(path) + obj_file);
  if (!garment) return garment.error();
  if (garment->positions.size() != out.references.size())
    return detail::file_error(path, ErrorCode::kParseError,
                              obj_file + " has " + std::to_string(garment->positions.size()) +
                                  " vertices, the binding " + std::to_string(out.references.size()));
  if (out.name.empty()) out.name = file_stem(path);

  // The formula works in the file's axes and units: the body mesh is taken back to them.
  const Transform& to_model = body.mesh.to_model;
  const Transform to_file = to_model.inverse();
  const auto file_pos = [&](std::uint32_t v) { return Vec3(to_file * body.mesh.positions[v]); };
  Vec3 s = Vec3::Ones();
  for (int axis = 0; axis < 3; ++axis) {
    const AxisScale& a = scales[static_cast<std::size_t>(axis)];
    if (a.given)
      s[axis] = std::fabs(file_pos(a.a)[axis] - file_pos(a.b)[axis]) / a.ref;
    else
      out.warnings.push_back(std::string(1, char('x' + axis)) + "_scale missing: offsets unscaled on that axis");
  }
  out.mesh.triangles = garment->triangles;
  out.mesh.positions.resize(out.references.size());
  for (std::size_t i = 0; i < out.references.size(); ++i) {
    Vec3 p = offsets[i].cwiseProduct(s);
    for (int k = 0; k < 3; ++k)
      p += out.reference_weights[i][k] * file_pos(out.references[i][static_cast<std::size_t>(k)]);
    out.mesh.positions[i] = to_model * p;
  }

  // Skin: the references' weights, blended.
  std::vector<std::uint16_t> joints;
  std::vector<Real> weights;
  out.skin.resize(out.references.size());
  for (std::size_t i = 0; i < out.references.size(); ++i) {
    joints.clear();
    weights.clear();
    for (int k = 0; k < 3; ++k) {
      const SkinWeights& sw = body.mesh_weights[out.references[i][static_cast<std::size_t>(k)]];
      for (int m = 0; m < kMaxInfluences; ++m) {
        const Real w = out.reference_weights[i][k] * sw.weights[static_cast<std::size_t>(m)];
        if (w <= 0) continue;
        const auto at = std::find(joints.begin(), joints.end(), sw.joints[static_cast<std::size_t>(m)]);
        if (at == joints.end()) {
          joints.push_back(sw.joints[static_cast<std::size_t>(m)]);
          weights.push_back(w);
        } else {
          weights[static_cast<std::size_t>(at - joints.begin())] += w;
        }
      }
    }
    out.skin[i] = make_skin_weights(joints.data(), weights.data(), joints.size(), 0);
  }

  // Hidden body vertices, as body indices.
  const std::vector<std::uint32_t> to_body = mesh_to_body(body.body_to_mesh, n_mesh);
  for (long raw : deleted)
    if (to_body[static_cast<std::size_t>(raw)] != ~0u)
      out.hidden_body_vertices.push_back(to_body[static_cast<std::size_t>(raw)]);
  std::sort(out.hidden_body_vertices.begin(), out.hidden_body_vertices.end());
  out.hidden_body_vertices.erase(std::unique(out.hidden_body_vertices.begin(), out.hidden_body_vertices.end()),
                                 out.hidden_body_vertices.end());

  // Out of the body: the binding was made on a different body shape and leaves some vertices inside.
  if (settings.push_out > 0) {
    const TriangleMesh& skin = body.body.skin.mesh;
    const BodySurface surface(body.body);
    std::vector<Vec3> normals;
    compute_vertex_normals(skin.positions, skin.triangles, normals);
    for (Vec3& p : out.mesh.positions) {
      const ClosestPoint cp = surface.index().closest_point(p);
      if (!cp.found()) continue;
      const Triangle& tri = skin.triangles[cp.triangle];
      Vec3 n = interpolate(normals, tri, cp.barycentric);
      if (!(n.norm() > Real(1e-6))) continue;
      n.normalize();
      const Real height = (p - cp.point).dot(n);
      if (height >= settings.push_out) continue;
      const Vec3 moved = cp.point + settings.push_out * n;
      out.max_push_out = std::max(out.max_push_out, (moved - p).norm());
      p = moved;
      ++out.pushed_out;
    }
  }
  if (Status st = validate_mesh(out.mesh); !st)
    return detail::file_error(path, ErrorCode::kParseError, "the placed garment is invalid: " + st.message());
  return out;
}

}  // namespace clothsim::io

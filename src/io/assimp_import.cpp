// SPDX-License-Identifier: MIT
//
// Every assimp call of clothsim lives in this file.
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <unordered_map>

#include "clothsim/io/import.h"
#include "detail/text.h"

namespace clothsim::io {

bool import_available() { return true; }

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string extension_of(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of("/\\");
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(path.substr(dot + 1));
}

Error fail(const std::string& file, ErrorCode code, const std::string& what) { return make_error(code, "'" + file + "': " + what); }

std::uint32_t read_u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 | std::uint32_t(b[at + 3]) << 24;
}

std::size_t first_non_space(const std::vector<std::uint8_t>& b) {
  std::size_t i = 0;
  if (b.size() >= 3 && b[0] == 0xEF && b[1] == 0xBB && b[2] == 0xBF) i = 3;  // UTF-8 byte order mark
  while (i < b.size() && std::isspace(b[i])) ++i;
  return i;
}

// assimp's integer parse returns without advancing past a number that overflows 64 bits, and its
// PLY and text .X readers then loop on the same characters (growing memory, or forever; found
// by fuzz_import). Digits after a '.' do not count: assimp reads only the first of them.
Status check_number_lengths(const std::vector<std::uint8_t>& b, std::size_t from) {
  std::size_t digits = 0;  // of the digit run ending at i
  bool fraction = false;
  for (std::size_t i = from; i < b.size(); ++i) {
    const bool digit = b[i] >= '0' && b[i] <= '9';
    if (digit && digits == 0) fraction = i > from && b[i - 1] == '.';
    digits = digit ? digits + 1 : 0;
    if (!fraction && digits > 18) return make_error(ErrorCode::kParseError, "a number with more than 18 integer digits");
  }
  return {};
}

// The PLY data after the header (from `at`) holds at least what its elements declare.
Status check_ply_data(const std::vector<std::uint8_t>& b, std::size_t at, bool ascii, long double min_values, long double min_bytes) {
  const auto bad = [](const std::string& why) { return make_error(ErrorCode::kParseError, why); };
  const std::size_t data = b.size() - at;
  if (!ascii && min_bytes > static_cast<long double>(data))
    return bad("truncated: the elements need at least " + std::to_string(static_cast<std::uint64_t>(std::min(min_bytes, 1e18L))) +
               " data bytes, the file has " + std::to_string(data));
  if (!ascii) return {};
  if (Status s = check_number_lengths(b, at); !s) return s;
  std::uint64_t values = 0;
  for (std::size_t i = at; i < b.size(); ++i) values += !std::isspace(b[i]) && (i == at || std::isspace(b[i - 1])) ? 1 : 0;
  if (min_values > static_cast<long double>(values))
    return bad("truncated: the elements need at least " + std::to_string(static_cast<std::uint64_t>(std::min(min_values, 1e18L))) +
               " values, the file has " + std::to_string(values));
  return {};
}

// assimp 5.2 loops forever on some malformed PLY headers (no end_header line, or one with bytes
// glued to it; found by fuzz_import), and makes half-filled meshes of data shorter than the
// header declares (one made its triangulation abort). The header is small: check its grammar,
// then that the data holds at least what the elements declare (each list counts its length
// field) and no overlong number.
Status check_ply_header(const std::vector<std::uint8_t>& b) {
  const auto bad = [](const std::string& why) { return make_error(ErrorCode::kParseError, why); };
  std::size_t at = 0;
  const auto next_line = [&](std::string& line) {
    const std::size_t start = at;
    while (at < b.size() && b[at] != '\n') ++at;
    if (at == b.size()) return false;  // the header never ends with a newline
    line.assign(b.begin() + static_cast<std::ptrdiff_t>(start), b.begin() + static_cast<std::ptrdiff_t>(at));
    ++at;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  std::string line;
  if (!next_line(line) || line != "ply") return bad("no 'ply' line");
  static const std::pair<const char*, int> kTypes[] = {
      {"char", 1},  {"uchar", 1}, {"int8", 1},  {"uint8", 1},  {"short", 2},   {"ushort", 2},  {"int16", 2},   {"uint16", 2},
      {"int", 4},   {"uint", 4},  {"int32", 4}, {"uint32", 4}, {"float", 4},   {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto type_size = [&](const std::string& t) {
    for (const auto& [name, size] : kTypes)
      if (t == name) return size;
    return 0;
  };
  // Lower bounds of the data every element declares: values (ASCII) and bytes (binary), saturated.
  long double min_values = 0, min_bytes = 0, element_count = 0, element_values = 0, element_bytes = 0;
  const auto close_element = [&] {
    min_values += element_count * element_values;
    min_bytes += element_count * element_bytes;
  };
  bool format = false, ascii = false, in_element = false;
  for (int lines = 0; lines < 10000; ++lines) {
    if (!next_line(line)) return bad("the header has no end_header line");
    if (std::any_of(line.begin(), line.end(), [](char c) { return c != '\t' && (c < 32 || c > 126); }))
      return bad("binary bytes in the text header");
    std::istringstream words(line);
    std::string keyword, a, c, d, extra;
    words >> keyword;
    if (keyword == "end_header") {
      if (line != "end_header") return bad("bytes after end_header on its line");
      close_element();
      return check_ply_data(b, at, ascii, min_values, min_bytes);
    }
    if (keyword == "comment" || keyword == "obj_info" || keyword.empty()) continue;
    if (keyword == "format") {
      words >> a >> c;
      if (a != "ascii" && a != "binary_little_endian" && a != "binary_big_endian") return bad("unknown format '" + a + "'");
      format = true;
      ascii = a == "ascii";
    } else if (keyword == "element") {
      std::uint64_t count = 0;
      if (!(words >> a >> count) || (words >> extra)) return bad("malformed element line '" + line + "'");
      if (in_element) close_element();
      in_element = true;
      element_count = static_cast<long double>(count);
      element_values = element_bytes = 0;
    } else if (keyword == "property") {
      if (!in_element) return bad("a property before any element");
      words >> a;
      if (a == "list") {
        if (!(words >> c >> d >> extra) || type_size(c) == 0 || type_size(d) == 0) return bad("malformed list property '" + line + "'");
        element_bytes += type_size(c);  // the list's length; its items may be none
      } else if (type_size(a) == 0 || !(words >> c)) {
        return bad("malformed property '" + line + "'");
      } else {
        element_bytes += type_size(a);
      }
      element_values += 1;
    } else {
      return bad("unknown header line '" + line.substr(0, 40) + "'");
    }
    if (!format && keyword != "format") return bad("the format line must come first");
  }
  return bad("the header is longer than 10000 lines");
}

// assimp 5.2's Collada reader trusts an array's count attribute and an accessor's count × stride,
// and dereferences past the data when they disagree, and it cannot skip a non-number in an index
// list (all found by fuzz_import): check the three.
Status check_collada_data(const std::vector<std::uint8_t>& b) {
  const std::string text(b.begin(), b.end());
  const auto attribute = [](const std::string& tag, const std::string& name) -> std::string {
    const std::size_t at = tag.find(" " + name + "=\"");
    if (at == std::string::npos) return {};
    const std::size_t start = at + name.size() + 3, end = tag.find('"', start);
    return end == std::string::npos ? std::string() : tag.substr(start, end - start);
  };
  const auto number = [](const std::string& v, std::uint64_t fallback) -> std::uint64_t {
    if (v.empty()) return fallback;
    if (v.size() > 15 || !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; })) return UINT64_MAX;
    return std::stoull(v);
  };
  std::unordered_map<std::string, std::uint64_t> array_size;
  static const char* const kArrays[] = {"<float_array", "<int_array", "<Name_array", "<IDREF_array", "<bool_array"};
  for (const char* kind : kArrays) {
    for (std::size_t at = text.find(kind); at != std::string::npos; at = text.find(kind, at + 1)) {
      const std::size_t tag_end = text.find('>', at);
      if (tag_end == std::string::npos) return make_error(ErrorCode::kParseError, "unterminated array tag");
      const std::string tag = text.substr(at, tag_end - at);
      const std::uint64_t declared = number(attribute(tag, "count"), UINT64_MAX);
      std::uint64_t values = 0;
      if (tag.back() != '/') {
        const std::size_t close = text.find('<', tag_end);
        std::istringstream words(text.substr(tag_end + 1, (close == std::string::npos ? text.size() : close) - tag_end - 1));
        for (std::string w; words >> w;) ++values;
      }
      if (declared != values)
        return make_error(ErrorCode::kParseError, std::string(kind + 1) + " '" + attribute(tag, "id") + "' declares " +
                                                      attribute(tag, "count") + " values and holds " + std::to_string(values));
      array_size[attribute(tag, "id")] = values;
    }
  }
  // Index lists hold integers only: on other bytes between its indices assimp's reader grows
  // memory without bound.
  for (const char* tag : {"<p>", "<v>", "<vcount>"}) {
    const std::size_t length = std::strlen(tag);
    for (std::size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + length)) {
      const std::size_t close = std::min(text.find('<', at + length), text.size());
      for (std::size_t i = at + length; i < close; ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (!std::isdigit(c) && !std::isspace(c) && c != '-' && c != '+')
          return make_error(ErrorCode::kParseError, std::string(tag) + " holds something other than integer indices");
      }
    }
  }
  for (std::size_t at = text.find("<accessor"); at != std::string::npos; at = text.find("<accessor", at + 1)) {
    const std::string tag = text.substr(at, text.find('>', at) - at);
    std::string source = attribute(tag, "source");
    if (!source.empty() && source[0] == '#') source.erase(0, 1);
    const auto array = array_size.find(source);
    const std::uint64_t count = number(attribute(tag, "count"), 0), stride = number(attribute(tag, "stride"), 1),
                        offset = number(attribute(tag, "offset"), 0);
    if (array != array_size.end() && count > 0 && (count > array->second || stride > array->second || offset > array->second ||
                                                   offset + (count - 1) * stride + 1 > array->second))
      return make_error(ErrorCode::kParseError, "an accessor of '" + source + "' reads past its " + std::to_string(array->second) + " values");
  }
  return {};
}

// What can be checked before assimp sees the bytes: the format's signature and declared sizes.
Status precheck(const std::vector<std::uint8_t>& b, const std::string& ext, const std::string& file) {
  if (b.empty()) return fail(file, ErrorCode::kParseError, "the file is empty");
  const auto starts_with = [&](const char* magic) {
    const std::size_t n = std::strlen(magic);
    return b.size() >= n && std::memcmp(b.data(), magic, n) == 0;
  };
  const bool has_nul = std::find(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(b.size(), 4096)),
                                 std::uint8_t{0}) != b.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(b.size(), 4096));
  if (ext == "glb") {
    if (b.size() < 20 || !starts_with("glTF")) return fail(file, ErrorCode::kParseError, "not a binary glTF (no 'glTF' header)");
    const std::uint32_t version = read_u32(b, 4), length = read_u32(b, 8), chunk = read_u32(b, 12);
    if (version != 2) return fail(file, ErrorCode::kUnsupported, "GLB version " + std::to_string(version) + " (only 2 is read)");
    if (length > b.size())
      return fail(file, ErrorCode::kParseError, "truncated GLB: the header says " + std::to_string(length) + " bytes, the file has " +
                                                    std::to_string(b.size()));
    if (std::uint64_t(chunk) + 20 > length) return fail(file, ErrorCode::kParseError, "corrupt GLB: its JSON chunk runs past the end");
  } else if (ext == "gltf") {
    const std::size_t i = first_non_space(b);
    if (i >= b.size() || b[i] != '{') return fail(file, ErrorCode::kParseError, "not a glTF JSON file");
  } else if (ext == "x") {
    if (!starts_with("xof ")) return fail(file, ErrorCode::kParseError, "not a DirectX .X file (no 'xof ' header)");
    if (b.size() >= 12 && std::memcmp(b.data() + 8, "txt ", 4) == 0)
      if (Status s = check_number_lengths(b, 12); !s) return fail(file, ErrorCode::kParseError, "corrupt .X: " + s.message());
  } else if (ext == "fbx") {
    const bool binary = starts_with("Kaydara FBX Binary");
    if (!binary && has_nul) return fail(file, ErrorCode::kParseError, "not an FBX file (neither binary nor text FBX)");
    if (binary && b.size() < 27) return fail(file, ErrorCode::kParseError, "truncated FBX header");
  } else if (ext == "obj" || ext == "dae") {
    if (has_nul) return fail(file, ErrorCode::kParseError, "not a text " + ext + " file (binary bytes in it)");
    if (ext == "dae") {
      const std::size_t i = first_non_space(b);
      if (i >= b.size() || b[i] != '<') return fail(file, ErrorCode::kParseError, "not a Collada (XML) file");
      if (Status s = check_collada_data(b); !s) return fail(file, ErrorCode::kParseError, "corrupt Collada: " + s.message());
    }
  } else if (ext == "ply") {
    if (Status s = check_ply_header(b); !s) return fail(file, ErrorCode::kParseError, "corrupt PLY: " + s.message());
  } else if (ext == "zae") {
    if (!starts_with("PK\x03\x04")) return fail(file, ErrorCode::kParseError, "not a zipped Collada (.zae) file");
  }
  return {};
}

Result<std::vector<std::uint8_t>> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path, ErrorCode::kIoError, "cannot open the file (missing or unreadable)");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return fail(path, ErrorCode::kIoError, "read error");
  return bytes;
}

// Owns the assimp importer (and so the scene).
struct LoadedScene {
  Assimp::Importer importer;
  const aiScene* scene = nullptr;
};

// Checks every face's indices and recomputes each mesh's primitive-type mask from its faces. A
// loader that declares polygons it did not produce (a truncated PLY does) trips an assert in
// assimp's triangulation; the mask is the importer's own data, so it is fixed in place.
Status repair_primitive_types(const aiScene* scene) {
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    aiMesh* mesh = scene->mMeshes[m];
    if (mesh == nullptr) return make_error(ErrorCode::kParseError, "mesh " + std::to_string(m) + " is missing");
    if (mesh->mNumFaces > 0 && mesh->mFaces == nullptr) return make_error(ErrorCode::kParseError, "mesh " + std::to_string(m) + " has no face array");
    unsigned types = 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices == 0 || face.mIndices == nullptr)
        return make_error(ErrorCode::kParseError, "mesh " + std::to_string(m) + " face " + std::to_string(f) + " has no indices");
      for (unsigned i = 0; i < face.mNumIndices; ++i)
        if (face.mIndices[i] >= mesh->mNumVertices)
          return make_error(ErrorCode::kParseError, "mesh " + std::to_string(m) + " face " + std::to_string(f) + " indexes past its vertices");
      types |= face.mNumIndices == 1   ? aiPrimitiveType_POINT
               : face.mNumIndices == 2 ? aiPrimitiveType_LINE
               : face.mNumIndices == 3 ? aiPrimitiveType_TRIANGLE
                                       : aiPrimitiveType_POLYGON;
    }
    mesh->mPrimitiveTypes = types;
  }
  return {};
}

Status read_scene(LoadedScene& out, const std::vector<std::uint8_t>& bytes, const std::string& ext, const std::string& file,
                  unsigned flags) {
  if (Status s = precheck(bytes, ext, file); !s) return s;
  out.importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);  // collapse FBX pivot nodes
  out.importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Load and validate first, post-process after our own face check: assimp's post-processing
  // steps assert (abort) on face data its loaders produced wrongly.
  out.scene = out.importer.ReadFileFromMemory(bytes.data(), bytes.size(), aiProcess_ValidateDataStructure, ext.c_str());
  if (out.scene == nullptr) return fail(file, ErrorCode::kParseError, std::string("assimp: ") + out.importer.GetErrorString());
  if (Status s = repair_primitive_types(out.scene); !s) return fail(file, ErrorCode::kParseError, s.message());
  out.scene = out.importer.ApplyPostProcessing(flags | aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (out.scene == nullptr) return fail(file, ErrorCode::kParseError, std::string("assimp: ") + out.importer.GetErrorString());
  if ((out.scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 || out.scene->mRootNode == nullptr)
    return fail(file, ErrorCode::kParseError, "the file holds no complete scene");
  return {};
}

Transform to_transform(const aiMatrix4x4& m) {
  Transform t = Transform::Identity();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = static_cast<Real>(m[static_cast<unsigned>(r)][static_cast<unsigned>(c)]);
  return t;
}

bool near_equal(const Transform& a, const Transform& b) {
  const Real scale = std::max(Real(1), a.matrix().cwiseAbs().maxCoeff());
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() <= Real(1e-3) * scale;
}

struct NodeTable {
  std::vector<const aiNode*> nodes;  // depth-first, parents first
  std::vector<int> parent;
  std::vector<Transform> global;     // file frame (no canonical transform)
  std::unordered_map<std::string, int> by_name;
  std::vector<int> node_of_mesh;

  explicit NodeTable(const aiScene* scene) {
    node_of_mesh.assign(scene->mNumMeshes, -1);
    std::function<void(const aiNode*, int)> visit = [&](const aiNode* n, int p) {
      const int id = static_cast<int>(nodes.size());
      nodes.push_back(n);
      parent.push_back(p);
      global.push_back(p < 0 ? to_transform(n->mTransformation) : Transform(global[static_cast<std::size_t>(p)] * to_transform(n->mTransformation)));
      by_name.emplace(n->mName.C_Str(), id);  // first of a name wins
      for (unsigned i = 0; i < n->mNumMeshes; ++i)
        if (n->mMeshes[i] < node_of_mesh.size() && node_of_mesh[n->mMeshes[i]] < 0) node_of_mesh[n->mMeshes[i]] = id;
      for (unsigned i = 0; i < n->mNumChildren; ++i) visit(n->mChildren[i], id);
    };
    visit(scene->mRootNode, -1);
  }
  int find(const aiString& name) const {
    const auto it = by_name.find(name.C_Str());
    return it == by_name.end() ? -1 : it->second;
  }
  // A bone's node: assimp's armature link when it has one (names can repeat), else by name.
  int find(const aiBone* bone) const {
    if (bone->mNode != nullptr)
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i] == bone->mNode) return static_cast<int>(i);
    return find(bone->mName);
  }
};

std::vector<unsigned> select_meshes(const aiScene* scene, const ImportSettings& s, std::vector<std::string>& missing) {
  std::vector<unsigned> out;
  std::set<std::string> wanted(s.meshes.begin(), s.meshes.end()), found;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* m = scene->mMeshes[i];
    if ((m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0 || m->mNumFaces == 0) continue;
    if (!wanted.empty() && wanted.count(m->mName.C_Str()) == 0) continue;
    found.insert(m->mName.C_Str());
    out.push_back(i);
  }
  for (const std::string& w : wanted)
    if (found.count(w) == 0) missing.push_back(w);
  return out;
}

struct BodyImport {
  Body body;
  ImportInfo info;
};

// Bones of the selected meshes, by name: where the first mesh naming a bone put it.
struct BoneSet {
  std::map<std::string, std::pair<unsigned, unsigned>> where;  // name → (mesh, bone index)
  std::size_t weighted = 0;                                     // bones with some weight > 0
};

BoneSet collect_bones(const aiScene* scene, const std::vector<unsigned>& meshes) {
  BoneSet out;
  std::set<std::string> weighted;
  for (unsigned mi : meshes) {
    const aiMesh* m = scene->mMeshes[mi];
    for (unsigned b = 0; b < m->mNumBones; ++b) {
      const aiBone* bone = m->mBones[b];
      out.where.emplace(bone->mName.C_Str(), std::make_pair(mi, b));
      for (unsigned w = 0; w < bone->mNumWeights; ++w)
        if (bone->mWeights[w].mWeight > 0) {
          weighted.insert(bone->mName.C_Str());
          break;
        }
    }
  }
  out.weighted = weighted.size();
  return out;
}

// Joints: every bone node and its ancestors (the scene root included, so that the root
// transform and the canonical frame sit in one joint), in depth-first order. Without bones, one
// root joint. Returns whether the body is skinned; `joint_of_node` maps nodes to joints.
bool build_skeleton(const aiScene* scene, const NodeTable& table, const BoneSet& bones, const Transform& canon, Body& body,
                    std::vector<int>& joint_of_node, std::vector<std::string>& missing_bones) {
  std::vector<char> is_joint(table.nodes.size(), 0);
  for (const auto& [name, where] : bones.where) {
    int n = table.find(scene->mMeshes[where.first]->mBones[where.second]);
    if (n < 0) {
      missing_bones.push_back(name);
      continue;
    }
    for (; n >= 0 && !is_joint[static_cast<std::size_t>(n)]; n = table.parent[static_cast<std::size_t>(n)]) is_joint[static_cast<std::size_t>(n)] = 1;
  }
  const bool skinned = !bones.where.empty() && std::count(is_joint.begin(), is_joint.end(), char(1)) > 0;
  joint_of_node.assign(table.nodes.size(), -1);
  if (!skinned) {
    body.skeleton.add_joint("root", -1, JointTransform{}, Transform::Identity());
    body.warnings.push_back("no skeleton in the file: loaded as a static body with one root joint");
    return false;
  }
  for (std::size_t n = 0; n < table.nodes.size(); ++n) {
    if (!is_joint[n]) continue;
    const int p = table.parent[n];
    Transform local = to_transform(table.nodes[n]->mTransformation);
    if (p < 0) local = canon * local;
    const Transform rest_global = canon * table.global[n];
    joint_of_node[n] = body.skeleton.add_joint(table.nodes[n]->mName.C_Str(), p < 0 ? -1 : joint_of_node[static_cast<std::size_t>(p)],
                                               decompose(local), rest_global.inverse());
  }
  return true;
}

// The transform from a mesh's vertices to the model frame. Skinned: what its bones say at rest
// (G·offset, the same for every bone when the rest pose is the bind pose, taken when 90 % of
// the bones agree); else, or when they disagree (counted in rest_differs), its node's.
Transform mesh_to_model(const NodeTable& table, const aiMesh* m, int node, bool skinned, std::size_t& rest_differs) {
  const Transform node_global = node >= 0 ? table.global[static_cast<std::size_t>(node)] : Transform::Identity();
  if (!skinned || m->mNumBones == 0) return node_global;
  std::vector<Transform> k;
  for (unsigned b = 0; b < m->mNumBones; ++b) {
    const int bn = table.find(m->mBones[b]);
    if (bn >= 0 && m->mBones[b]->mNumWeights > 0) k.push_back(table.global[static_cast<std::size_t>(bn)] * to_transform(m->mBones[b]->mOffsetMatrix));
  }
  std::size_t best = 0, best_votes = 0;
  for (std::size_t i = 0; i < k.size(); ++i) {
    std::size_t votes = 0;
    for (const Transform& other : k) votes += near_equal(k[i], other) ? 1 : 0;
    if (votes > best_votes) {
      best = i;
      best_votes = votes;
    }
  }
  if (!k.empty() && best_votes * 10 >= k.size() * 9) return k[best];
  if (!k.empty()) ++rest_differs;
  return node_global;
}

// A bone named by a mesh but missing from the hierarchy: attached to the joint nearest to where
// its offset puts it, at that bind placement.
std::int32_t attach_missing_bone(Skeleton& skeleton, const std::string& name, const Transform& inverse_bind) {
  const Transform bind_global = inverse_bind.inverse();
  std::int32_t parent = 0;
  Real best = std::numeric_limits<Real>::infinity();
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    const Real d = (skeleton.inverse_bind[j].inverse().translation() - bind_global.translation()).norm();
    if (d < best) {
      best = d;
      parent = static_cast<std::int32_t>(j);
    }
  }
  const Transform parent_rest = skeleton.inverse_bind[static_cast<std::size_t>(parent)].inverse();
  return skeleton.add_joint(name, parent, decompose(parent_rest.inverse() * bind_global), inverse_bind);
}

// Per-vertex influences of one mesh (joint, weight), and the bones' bind transforms in the
// canonical frame (inverse bind = offset · to_canonical⁻¹), the first mesh naming a bone winning.
std::vector<std::vector<std::pair<std::uint16_t, Real>>> mesh_influences(const aiMesh* m, const Transform& to_canonical,
                                                                         bool skinned, Body& body,
                                                                         std::set<std::string>& bound_bones) {
  std::vector<std::vector<std::pair<std::uint16_t, Real>>> influences(m->mNumVertices);
  const Transform to_canonical_inverse = to_canonical.inverse();
  for (unsigned b = 0; b < m->mNumBones; ++b) {
    const aiBone* bone = m->mBones[b];
    const std::string name = bone->mName.C_Str();
    const Transform inverse_bind = to_transform(bone->mOffsetMatrix) * to_canonical_inverse;
    std::int32_t joint = body.skeleton.find(name);
    if (joint < 0 && skinned) joint = attach_missing_bone(body.skeleton, name, inverse_bind);
    if (joint < 0) continue;
    if (bound_bones.insert(name).second) body.skeleton.inverse_bind[static_cast<std::size_t>(joint)] = inverse_bind;
    for (unsigned w = 0; w < bone->mNumWeights; ++w) {
      const aiVertexWeight& vwt = bone->mWeights[w];
      if (vwt.mVertexId < m->mNumVertices && vwt.mWeight > 0)
        influences[vwt.mVertexId].push_back({static_cast<std::uint16_t>(joint), static_cast<Real>(vwt.mWeight)});
    }
  }
  return influences;
}

// Appends one mesh's vertices (in the canonical frame), triangles and weights to the body;
// vertices without a weight are bound to the joint of the mesh's node (counted in `unweighted`).
void append_mesh(const aiMesh* m, std::uint32_t mesh_index, const Transform& to_canonical, bool skinned, std::int32_t mesh_joint,
                 Body& body, std::set<std::string>& bound_bones, std::size_t& unweighted) {
  const auto base = static_cast<std::uint32_t>(body.skin.mesh.positions.size());
  for (unsigned v = 0; v < m->mNumVertices; ++v) {
    const aiVector3D& p = m->mVertices[v];
    body.skin.mesh.positions.push_back(to_canonical * Vec3(p.x, p.y, p.z));
    body.source_mesh.push_back(mesh_index);
  }
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    const aiFace& face = m->mFaces[f];
    if (face.mNumIndices != 3) continue;
    body.skin.mesh.triangles.push_back({{base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]}});
  }
  body.mesh_names.emplace_back(m->mName.C_Str());
  const auto influences = mesh_influences(m, to_canonical, skinned, body, bound_bones);
  std::vector<std::uint16_t> vj;
  std::vector<Real> vw;
  for (unsigned v = 0; v < m->mNumVertices; ++v) {
    vj.clear();
    vw.clear();
    for (const auto& [j, w] : influences[v]) {
      vj.push_back(j);
      vw.push_back(w);
    }
    if (skinned && m->mNumBones > 0 && vj.empty()) ++unweighted;
    body.skin.weights.push_back(make_skin_weights(vj.data(), vw.data(), vj.size(), static_cast<std::uint16_t>(mesh_joint)));
  }
}

// One assimp channel as a joint channel: ticks → seconds (repeated times dropped), and the
// canonical frame on the keys of a root joint.
JointChannel import_channel(const aiNodeAnim* ch, std::int32_t joint, bool root, double tps, const Transform& canon) {
  const Real canon_scale = canon.linear().col(0).norm();
  const Quat canon_rotation(canon.linear() / canon_scale);
  JointChannel jc;
  jc.joint = joint;
  const auto push_time = [&](std::vector<Real>& times, double ticks) {
    const Real t = static_cast<Real>(ticks / tps);
    if (!times.empty() && !(t > times.back())) return false;
    times.push_back(t);
    return true;
  };
  for (unsigned k = 0; k < ch->mNumPositionKeys; ++k) {
    const aiVector3D& p = ch->mPositionKeys[k].mValue;
    if (push_time(jc.translation.times, ch->mPositionKeys[k].mTime))
      jc.translation.values.push_back(root ? Vec3(canon.linear() * Vec3(p.x, p.y, p.z)) : Vec3(p.x, p.y, p.z));
  }
  for (unsigned k = 0; k < ch->mNumRotationKeys; ++k) {
    const aiQuaternion& q = ch->mRotationKeys[k].mValue;
    if (push_time(jc.rotation.times, ch->mRotationKeys[k].mTime)) {
      const Quat r = Quat(q.w, q.x, q.y, q.z).normalized();
      jc.rotation.values.push_back(root ? Quat(canon_rotation * r) : r);
    }
  }
  for (unsigned k = 0; k < ch->mNumScalingKeys; ++k) {
    const aiVector3D& sc = ch->mScalingKeys[k].mValue;
    if (push_time(jc.scale.times, ch->mScalingKeys[k].mTime))
      jc.scale.values.push_back(root ? Vec3(canon_scale * Vec3(sc.x, sc.y, sc.z)) : Vec3(sc.x, sc.y, sc.z));
  }
  return jc;
}

// Every clip of the scene on the body's skeleton (channels of other nodes are skipped and counted).
void import_clips(const aiScene* scene, const ImportSettings& settings, const Transform& canon, BodyImport& out) {
  Body& body = out.body;
  for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
    const aiAnimation* anim = scene->mAnimations[a];
    AnimationClip clip;
    clip.name = anim->mName.length > 0 ? anim->mName.C_Str() : "clip" + std::to_string(a);
    double tps = anim->mTicksPerSecond;
    if (!(tps > 0)) {
      tps = settings.default_ticks_per_second;
      body.warnings.push_back("clip '" + clip.name + "' gives no ticks per second: using " + std::to_string(int(tps)));
    }
    clip.duration = static_cast<Real>(anim->mDuration / tps);
    std::size_t skipped = 0;
    for (unsigned c = 0; c < anim->mNumChannels; ++c) {
      const aiNodeAnim* ch = anim->mChannels[c];
      const std::int32_t joint = body.skeleton.find(ch->mNodeName.C_Str());
      if (joint < 0) {
        ++skipped;
        continue;
      }
      clip.channels.push_back(import_channel(ch, joint, body.skeleton.parents[static_cast<std::size_t>(joint)] < 0, tps, canon));
    }
    if (skipped > 0)
      body.warnings.push_back("clip '" + clip.name + "': " + std::to_string(skipped) + " channels animate nodes outside the skeleton (ignored)");
    out.info.clips.push_back({clip.name, anim->mDuration / tps, tps, anim->mNumChannels});
    body.clips.push_back(std::move(clip));
  }
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// A character from 5 cm to about 8 m tall as read is taken as given (raylib's robot is 4.5 m);
// a power of ten or more beyond a person's 1.7 m is a file in other units read as these
// (dwarf.x in metres: 70.8 m tall, in cm).
void warn_of_units(Body& body, const ImportSettings& settings) {
  const Real height = compute_bounds(body.skin.mesh.positions).extent().y();
  if (!(height > 0)) return;
  const Real decades = std::log10(height / Real(1.7));
  if (decades <= Real(0.7) && decades >= Real(-1.5)) return;
  // Decades below a metre of the units given (dm 1, cm 2, mm 3), then of the likely ones.
  const int given = settings.units == Units::kDecimetres ? 1 : settings.units == Units::kCentimetres ? 2 : settings.units == Units::kMillimetres ? 3 : 0;
  const int k = given + static_cast<int>(std::lround(decades));
  const char* likely = settings.scale > 0 ? nullptr : detail::unit_decades_name(k);
  char tall[64];
  std::snprintf(tall, sizeof tall, "%.3g m", double(height));
  body.warnings.push_back(std::string("the skin is ") + tall + " tall as read: " +
                          (likely ? std::string("likely in ") + likely + " (ImportSettings::units)" : std::string("check its units (ImportSettings::units)")));
}

Result<BodyImport> import_body(const aiScene* scene, const ImportSettings& settings, const std::string& file) {
  BodyImport out;
  Body& body = out.body;
  const NodeTable table(scene);
  const Transform canon = canonical_transform(settings);
  out.info.nodes = table.nodes.size();

  std::vector<std::string> missing_meshes;
  const std::vector<unsigned> meshes = select_meshes(scene, settings, missing_meshes);
  if (!missing_meshes.empty()) {
    std::vector<std::string> known;
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) known.emplace_back(scene->mMeshes[i]->mName.C_Str());
    return fail(file, ErrorCode::kInvalidArgument, "no mesh named '" + missing_meshes[0] + "' (meshes: " + join_names(known) + ")");
  }
  if (meshes.empty()) return fail(file, ErrorCode::kParseError, "the file has no triangle mesh");

  const BoneSet bones = collect_bones(scene, meshes);
  out.info.weighted_bones = bones.weighted;
  out.info.bones = bones.where.size();
  std::vector<int> joint_of_node;
  std::vector<std::string> missing_bones;
  const bool skinned = build_skeleton(scene, table, bones, canon, body, joint_of_node, missing_bones);

  std::size_t unweighted = 0, rest_differs = 0;
  std::set<std::string> bound_bones;
  for (std::size_t mesh_index = 0; mesh_index < meshes.size(); ++mesh_index) {
    const aiMesh* m = scene->mMeshes[meshes[mesh_index]];
    const int node = table.node_of_mesh[meshes[mesh_index]];
    const Transform to_canonical = canon * mesh_to_model(table, m, node, skinned, rest_differs);
    const std::int32_t mesh_joint = node >= 0 && joint_of_node[static_cast<std::size_t>(node)] >= 0 ? joint_of_node[static_cast<std::size_t>(node)] : 0;
    append_mesh(m, static_cast<std::uint32_t>(mesh_index), to_canonical, skinned, mesh_joint, body, bound_bones, unweighted);
    out.info.meshes.push_back({m->mName.C_Str(), m->mNumVertices, m->mNumFaces, m->mNumBones});
  }
  if (!missing_bones.empty())
    body.warnings.push_back(std::to_string(missing_bones.size()) + " bones named by the mesh are missing from the node hierarchy (" +
                            join_names(missing_bones) + "): attached to their nearest joint at the placement their offsets give");
  if (unweighted > 0)
    body.warnings.push_back(std::to_string(unweighted) + " vertices of skinned meshes carry no weight: bound rigidly to their mesh's node");
  if (rest_differs > 0)
    body.warnings.push_back(std::to_string(rest_differs) + " meshes have a rest pose that differs from their bind pose: placed by their node transform");
  warn_of_units(body, settings);
  import_clips(scene, settings, canon, out);

  if (Status s = validate_body(body); !s) return fail(file, ErrorCode::kParseError, "imported body is invalid: " + s.message());
  out.info.vertices = body.skin.mesh.positions.size();
  out.info.triangles = body.skin.mesh.triangles.size();
  out.info.joints = body.skeleton.joint_count();
  out.info.warnings = body.warnings;
  return out;
}

Result<BodyImport> load_body_bytes(const std::vector<std::uint8_t>& bytes, const std::string& ext, const std::string& file,
                                   const ImportSettings& settings) {
  LoadedScene loaded;
  if (Status s = read_scene(loaded, bytes, ext, file, aiProcess_JoinIdenticalVertices | aiProcess_PopulateArmatureData); !s)
    return s.error();
  Result<BodyImport> r = import_body(loaded.scene, settings, file);
  if (r) r->info.format = ext;
  return r;
}

Result<ImportedGarment> garment_from_scene(const aiScene* scene, const ImportSettings& settings, const std::string& file) {
  const NodeTable table(scene);
  const Transform canon = canonical_transform(settings);
  std::vector<std::string> missing;
  const std::vector<unsigned> meshes = select_meshes(scene, settings, missing);
  if (!missing.empty()) return fail(file, ErrorCode::kInvalidArgument, "no mesh named '" + missing[0] + "'");
  if (meshes.empty()) return fail(file, ErrorCode::kParseError, "the file has no triangle mesh");
  if (!(settings.weld_distance >= 0)) return fail(file, ErrorCode::kInvalidArgument, "weld_distance must be >= 0");

  ImportedGarment out;
  // Weld on a grid of weld_distance: seams split by UVs or normals share bit-identical positions.
  struct CellHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
      // In unsigned arithmetic: far cells overflow the product (signed overflow is undefined).
      return (std::size_t(c[0]) * 73856093u) ^ (std::size_t(c[1]) * 19349663u) ^ (std::size_t(c[2]) * 83492791u);
    }
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::uint32_t, CellHash> cells;
  const double cell = settings.weld_distance > 0 ? double(settings.weld_distance) : 0.0;
  bool colours = false;
  for (unsigned mi : meshes) colours |= scene->mMeshes[mi]->HasVertexColors(0);
  std::vector<Vec4> colour_sum;
  std::vector<Real> colour_count;
  for (unsigned mi : meshes) {
    const aiMesh* m = scene->mMeshes[mi];
    const int node = table.node_of_mesh[mi];
    const Transform to_canonical = canon * (node >= 0 ? table.global[static_cast<std::size_t>(node)] : Transform::Identity());
    const auto base = static_cast<std::uint32_t>(out.source_to_mesh.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      const aiVector3D& a = m->mVertices[v];
      if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.z))
        return fail(file, ErrorCode::kParseError, "vertex " + std::to_string(v) + " of mesh '" + m->mName.C_Str() + "' has a non-finite coordinate");
      const Vec3 p = to_canonical * Vec3(a.x, a.y, a.z);
      if (!all_finite_below(p, kMaxMeshCoordinate))  // validate_mesh's limit; also keeps the weld key in range
        return fail(file, ErrorCode::kParseError, "vertex " + std::to_string(v) + " of mesh '" + m->mName.C_Str() + "' lies beyond 1e9 m");
      std::uint32_t id;
      if (cell > 0) {
        const std::array<std::int64_t, 3> key = {std::llround(double(p.x()) / cell), std::llround(double(p.y()) / cell),
                                                 std::llround(double(p.z()) / cell)};
        const auto [it, inserted] = cells.emplace(key, static_cast<std::uint32_t>(out.mesh.positions.size()));
        id = it->second;
        if (inserted) out.mesh.positions.push_back(p);
      } else {
        id = static_cast<std::uint32_t>(out.mesh.positions.size());
        out.mesh.positions.push_back(p);
      }
      out.source_to_mesh.push_back(id);
      if (colours) {
        colour_sum.resize(out.mesh.positions.size(), Vec4::Zero());
        colour_count.resize(out.mesh.positions.size(), 0);
        if (m->HasVertexColors(0)) {
          const aiColor4D& c = m->mColors[0][v];
          colour_sum[id] += Vec4(c.r, c.g, c.b, c.a);
          colour_count[id] += 1;
        }
      }
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.mesh.triangles.push_back({{out.source_to_mesh[base + face.mIndices[0]], out.source_to_mesh[base + face.mIndices[1]],
                                     out.source_to_mesh[base + face.mIndices[2]]}});
    }
    out.mesh_names.emplace_back(m->mName.C_Str());
  }
  if (colours) {
    out.mesh.colors.resize(out.mesh.positions.size());
    for (std::size_t v = 0; v < out.mesh.colors.size(); ++v)
      out.mesh.colors[v] = colour_count[v] > 0 ? Vec4(colour_sum[v] / colour_count[v]) : Vec4(1, 1, 1, 1);
  }
  if (Status s = validate_mesh(out.mesh); !s) return fail(file, ErrorCode::kParseError, "garment is invalid: " + s.message());
  return out;
}

Result<ImportedGarment> load_garment_bytes(const std::vector<std::uint8_t>& bytes, const std::string& ext, const std::string& file,
                                           const ImportSettings& settings) {
  LoadedScene loaded;
  if (Status s = read_scene(loaded, bytes, ext, file, 0); !s) return s.error();
  return garment_from_scene(loaded.scene, settings, file);
}

}  // namespace

Result<Body> load_body(const std::string& path, const ImportSettings& settings) {
  Result<std::vector<std::uint8_t>> bytes = read_file(path);
  if (!bytes) return bytes.error();
  Result<BodyImport> r = load_body_bytes(bytes.value(), extension_of(path), path, settings);
  if (!r) return r.error();
  return std::move(r.value().body);
}

Result<Body> load_body_from_memory(const std::vector<std::uint8_t>& bytes, const std::string& hint, const ImportSettings& settings) {
  Result<BodyImport> r = load_body_bytes(bytes, lower(hint), "<memory:" + hint + ">", settings);
  if (!r) return r.error();
  return std::move(r.value().body);
}

Result<ImportedGarment> load_garment(const std::string& path, const ImportSettings& settings) {
  Result<std::vector<std::uint8_t>> bytes = read_file(path);
  if (!bytes) return bytes.error();
  return load_garment_bytes(bytes.value(), extension_of(path), path, settings);
}

Result<ImportedGarment> load_garment_from_memory(const std::vector<std::uint8_t>& bytes, const std::string& hint,
                                                 const ImportSettings& settings) {
  return load_garment_bytes(bytes, lower(hint), "<memory:" + hint + ">", settings);
}

Result<ImportInfo> inspect(const std::string& path, const ImportSettings& settings) {
  Result<std::vector<std::uint8_t>> bytes = read_file(path);
  if (!bytes) return bytes.error();
  Result<BodyImport> r = load_body_bytes(bytes.value(), extension_of(path), path, settings);
  if (!r) return r.error();
  return std::move(r.value().info);
}

}  // namespace clothsim::io

// SPDX-License-Identifier: MIT
#include "clothsim/io/obj.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "detail/text.h"

namespace clothsim::io {

namespace {}  // namespace

std::int32_t RawObj::find_group(const std::string& name) const {
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (groups[g] == name) return static_cast<std::int32_t>(g);
  return -1;
}

std::vector<std::uint32_t> RawObj::group_vertices(const std::string& name) const {
  const std::int32_t g = find_group(name);
  std::vector<std::uint32_t> out;
  if (g < 0) return out;
  for (std::size_t t = 0; t < triangles.size(); ++t)
    if (triangle_group[t] == static_cast<std::uint32_t>(g)) out.insert(out.end(), triangles[t].v, triangles[t].v + 3);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Result<RawObj> read_obj(const std::string& path, const ImportSettings& settings) {
  std::ifstream in(path);
  if (!in) return detail::file_error(path, ErrorCode::kIoError, "cannot open the file (missing or unreadable)");
  const Transform canon = canonical_transform(settings);
  RawObj obj;
  obj.to_model = canon;
  std::uint32_t group = 0;
  bool group_named = false;
  std::vector<long> face;
  std::string line;
  std::size_t line_number = 0;
  const auto at_line = [&](const std::string& what) { return detail::line_error(path, line_number, what); };
  while (std::getline(in, line)) {
    ++line_number;
    if (line.size() < 2) continue;
    if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      const std::vector<std::string> t = detail::split_words(line);
      Vec3 p;
      if (t.size() < 4 || !detail::parse_real(t[1], p.x()) || !detail::parse_real(t[2], p.y()) ||
          !detail::parse_real(t[3], p.z()))
        return at_line("a vertex needs three finite numbers");
      obj.positions.push_back(canon * p);
    } else if (line[0] == 'g' && (line[1] == ' ' || line[1] == '\t')) {
      std::string name = line.substr(2);
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t\r") + 1);
      auto it = std::find(obj.groups.begin(), obj.groups.end(), name);
      if (it == obj.groups.end()) it = obj.groups.insert(obj.groups.end(), name);
      group = static_cast<std::uint32_t>(it - obj.groups.begin());
      group_named = true;
    } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      const std::vector<std::string> t = detail::split_words(line);
      face.clear();
      for (std::size_t k = 1; k < t.size(); ++k) {
        long index = 0;
        if (!detail::parse_index(t[k], index) || index == 0) return at_line("bad face index '" + t[k] + "'");
        const long n = static_cast<long>(obj.positions.size());
        index = index < 0 ? n + index : index - 1;  // 1-based, or relative to the end
        if (index < 0 || index >= n) return at_line("face index '" + t[k] + "' names no vertex read so far");
        face.push_back(index);
      }
      if (face.size() < 3) return at_line("a face needs three vertices");
      if (!group_named && obj.groups.empty()) obj.groups.push_back("default");
      for (std::size_t k = 2; k < face.size(); ++k) {
        obj.triangles.push_back({{static_cast<std::uint32_t>(face[0]), static_cast<std::uint32_t>(face[k - 1]),
                                  static_cast<std::uint32_t>(face[k])}});
        obj.triangle_group.push_back(group);
      }
    }
  }
  if (obj.positions.empty()) return detail::file_error(path, ErrorCode::kParseError, "no vertices");
  return obj;
}

Status write_obj(const std::string& path, const TriangleMesh& mesh, const std::string& comment) {
  std::ofstream out(path);
  if (!out) return make_error(ErrorCode::kIoError, "'" + path + "': cannot write the file");
  if (!comment.empty()) out << "# " << comment << "\n";
  char line[96];
  for (const Vec3& p : mesh.positions) {
    std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", double(p.x()), double(p.y()), double(p.z()));
    out << line;
  }
  for (const Triangle& t : mesh.triangles) out << "f " << t.v[0] + 1 << ' ' << t.v[1] + 1 << ' ' << t.v[2] + 1 << '\n';
  if (!out) return make_error(ErrorCode::kIoError, "'" + path + "': write error");
  return {};
}

}  // namespace clothsim::io

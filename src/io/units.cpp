// SPDX-License-Identifier: MIT
//
// Units and axes of imported files: shared by the assimp import, the raw OBJ reader and the
// MakeHuman readers, so it builds with or without assimp (CLOTHSIM_WITH_IMPORT).
#include "clothsim/io/import.h"

namespace clothsim::io {

bool units_from_string(const std::string& text, Units& out) {
  if (text == "m") out = Units::kMetres;
  else if (text == "dm") out = Units::kDecimetres;
  else if (text == "cm") out = Units::kCentimetres;
  else if (text == "mm") out = Units::kMillimetres;
  else return false;
  return true;
}

bool up_axis_from_string(const std::string& text, UpAxis& out) {
  if (text == "y" || text == "Y") out = UpAxis::kY;
  else if (text == "z" || text == "Z") out = UpAxis::kZ;
  else if (text == "x" || text == "X") out = UpAxis::kX;
  else return false;
  return true;
}

Real metres_per_unit(Units units) {
  switch (units) {
    case Units::kMetres: return 1;
    case Units::kDecimetres: return Real(0.1);
    case Units::kCentimetres: return Real(0.01);
    case Units::kMillimetres: return Real(0.001);
  }
  return 1;
}

Transform canonical_transform(const ImportSettings& s) {
  const Real scale = metres_per_unit(s.units) * (s.scale > 0 ? s.scale : Real(1));
  Transform t = Transform::Identity();
  // The file's up axis becomes +Y (right-handed rotations).
  if (s.up == UpAxis::kZ) t.rotate(Eigen::AngleAxis<Real>(-kPi / 2, Vec3::UnitX()));  // +Z → +Y
  if (s.up == UpAxis::kX) t.rotate(Eigen::AngleAxis<Real>(kPi / 2, Vec3::UnitZ()));   // +X → +Y
  t.scale(scale);
  return t;
}

}  // namespace clothsim::io

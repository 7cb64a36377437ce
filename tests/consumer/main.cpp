// Builds a pinned cloth and steps it through the installed package; checks that the package's
// importer is there or not, as the build that made it was configured (CLOTHSIM_WITH_IMPORT).
#include <clothsim/clothsim.h>

#include <cstdio>

int main() {
  using namespace clothsim;
  TriangleMesh mesh;
  const int n = 8;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) mesh.positions.push_back(Vec3(Real(c) / (n - 1), 1 - Real(r) / (n - 1), 0));
  for (int r = 0; r + 1 < n; ++r)
    for (int c = 0; c + 1 < n; ++c) {
      const auto id = [&](int rr, int cc) { return static_cast<std::uint32_t>(rr * n + cc); };
      mesh.triangles.push_back({{id(r, c), id(r, c + 1), id(r + 1, c + 1)}});
      mesh.triangles.push_back({{id(r, c), id(r + 1, c + 1), id(r + 1, c)}});
    }
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back(Pin{static_cast<std::uint32_t>(c), kWorldJoint});
  auto asset = build_cloth(mesh, pins);
  if (!asset) return std::fprintf(stderr, "%s\n", asset.message().c_str()), 1;
  auto garment = Garment::create(asset.value());
  if (!garment) return 1;
  const Pose pose;
  for (int i = 0; i < 60; ++i)
    if (!garment->step(pose, 1.0f / 60.0f).ok()) return 1;
#ifdef EXPECT_IMPORT
  if (io::import_available() != bool(EXPECT_IMPORT)) return std::fprintf(stderr, "import_available() is wrong\n"), 1;
#endif
  if (!io::import_available()) {
    const auto body = io::load_body("any.glb");
    if (body || body.error().code != ErrorCode::kUnsupported) return std::fprintf(stderr, "load_body without assimp\n"), 1;
    std::printf("built without assimp: %s\n", body.message().c_str());
  }
  std::printf("clothsim %s: bottom corner at y = %.3f\n", version_string(), garment->positions()[n * n - 1].y());
  return garment->positions()[n * n - 1].y() < 0.01f ? 0 : 1;
}

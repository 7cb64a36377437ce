// SPDX-License-Identifier: MIT
//
// The import entry points of a library built with -DCLOTHSIM_WITH_IMPORT=OFF (no assimp): each
// returns kUnsupported with what to do instead. Everything else in clothsim::io (the raw OBJ
// reader, the MakeHuman rig, weights and .mhclo readers, units) works as in the full build.
#include "clothsim/io/import.h"

namespace clothsim::io {

namespace {
Error no_import(const char* function) {
  return make_error(ErrorCode::kUnsupported,
                    std::string(function) +
                        ": this clothsim was built with CLOTHSIM_WITH_IMPORT=OFF (no assimp). Rebuild with "
                        "-DCLOTHSIM_WITH_IMPORT=ON, or read OBJ files with io::read_obj (clothsim/io/obj.h) and "
                        "MakeHuman bodies with io::load_rigged_body (clothsim/io/makehuman.h)");
}
}  // namespace

bool import_available() { return false; }

Result<Body> load_body(const std::string&, const ImportSettings&) { return no_import("load_body"); }
Result<Body> load_body_from_memory(const std::vector<std::uint8_t>&, const std::string&, const ImportSettings&) {
  return no_import("load_body_from_memory");
}
Result<ImportedGarment> load_garment(const std::string&, const ImportSettings&) { return no_import("load_garment"); }
Result<ImportedGarment> load_garment_from_memory(const std::vector<std::uint8_t>&, const std::string&,
                                                 const ImportSettings&) {
  return no_import("load_garment_from_memory");
}
Result<ImportInfo> inspect(const std::string&, const ImportSettings&) { return no_import("inspect"); }

}  // namespace clothsim::io

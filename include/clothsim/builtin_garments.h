// SPDX-License-Identifier: MIT
//
// Garments generated to fit a body in its bind pose: a skirt, a cape and a torso tube from the
// body's own cross-sections, a t-shirt and trousers as offset surfaces of its skin cut at the
// waist, neck, sleeves and ankles (landmarks.h). Give the result to build_garment.
#pragma once

#include <string>
#include <vector>

#include "clothsim/asset.h"
#include "clothsim/body.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"

namespace clothsim {

/// Skirt, cape and tube: rings of vertices around the body's vertical axis through the pelvis.
struct SectionGarmentOptions {
  int around = 48;
  int rings = 21;
  Real offset = Real(0.006);  ///< m between the tight band and the body.
  Real length = 0;            ///< m (skirt); 0 = from the waist to just above the knees.
  Real hem_flare = Real(1.7);  ///< Skirt: hem radius / waist radius.
};

/// A skirt: the waistband follows the body's cross-section at the pelvis, the hem flares.
Result<TriangleMesh> make_skirt(const Body& body, const SectionGarmentOptions& options = {});
/// A tube around the torso from the chest to below the hips, hugging the chest.
Result<TriangleMesh> make_torso_tube(const Body& body, const SectionGarmentOptions& options = {});
/// A cape across the back (the body's −Z side) from the shoulder blades to the knees, `2 × rings − 1` rows.
Result<TriangleMesh> make_cape(const Body& body, const SectionGarmentOptions& options = {});

/// T-shirt and trousers: the skin's offset surface, tight (skinned) where `tight_offset` holds
/// and loosening to `loose_offset` toward the hems.
struct OffsetGarmentOptions {
  Real spacing = 0;  ///< m between vertices; 0 = height / 70.
  Real tight_offset = 0;  ///< m at the collar / waistband; 0 = min(height × 0.002, 4 mm):
                          ///< under RegionSettings::tight_floor, so it is skinned.
  Real loose_offset = 0;  ///< m at the hems; 0 = height × 0.015.
};

/// A t-shirt with short sleeves: from the hips to the base of the neck, sleeves cut halfway from
/// the shoulder to the elbow; tight over the shoulders.
Result<TriangleMesh> make_tshirt(const Body& body, const OffsetGarmentOptions& options = {});
/// Trousers from the waist to the ankles; tight at the waistband.
Result<TriangleMesh> make_trousers(const Body& body, const OffsetGarmentOptions& options = {});

/// The built-in garments by name: "skirt", "cape", "tube", "tshirt", "trousers".
const std::vector<std::string>& builtin_garment_names();
bool is_builtin_garment(const std::string& name);
/// The named built-in with its default options, fitted to `body` in its bind pose.
Result<TriangleMesh> make_builtin_garment(const Body& body, const std::string& name);
/// The build settings for the named built-in on `body` (give them to build_garment): the
/// defaults, with the skirt, tube and trousers following no arm joint, since hanging arms and
/// hands lie against them (SkinTransferSettings::follow_joints); the t-shirt's sleeves and the
/// cape's top over the shoulders follow the arm chains.
Result<BuildSettings> builtin_build_settings(const Body& body, const std::string& name);

}  // namespace clothsim

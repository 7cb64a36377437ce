// SPDX-License-Identifier: MIT
//
// Garment fitting: puts a garment made for another body (other units, size, place) onto this
// body's bind pose, before build_garment. Three steps: units from the garment's size, a
// similarity transform that takes the garment's openings (neck, sleeves, waist, trouser cuffs)
// to the body's landmarks, then a drape that pushes the cloth out of the body's triangle mesh
// while keeping its authored edge lengths. The result keeps the garment's topology and vertex
// order.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim {

/// A point of the garment (in its file's frame and units) and where on the body it goes (the
/// body's bind-pose frame, metres).
struct FitLandmark {
  Vec3 garment = Vec3::Zero();
  Vec3 body = Vec3::Zero();
};

struct FitSettings {
  /// A garment whose size says it is in other units (×10, ×100, ×1000 off) is rescaled; it is
  /// warned about either way.
  bool rescale_units = true;
  /// Height (m) of the body the garment was made for: it sets the scale when the openings do
  /// not (a poncho with one opening), and weighs a little against the openings otherwise.
  Real made_for_height = Real(1.75);
  /// Override the automatic registration: at least one pair (one: translation only, at the
  /// scale above; two or more: scale and translation, least squares).
  std::vector<FitLandmark> landmarks;
  /// Override it with a transform (garment file frame → body frame; applied after the units).
  std::optional<Transform> placement;
  Real clearance = Real(0.004);  ///< m kept between the cloth and the body's surface.
  Real max_stretch = Real(0.02);  ///< The drape keeps each edge within this of its authored length.
  /// Uniform growth allowed when the garment is too small to leave the body (1 = none): the
  /// rest lengths grow by 2 % a round until it fits or this is reached; reported and warned.
  Real max_grading = Real(1.15);
  int max_iterations = 400;
  Real settle_distance = Real(1e-4);  ///< m: settled when no vertex moves more in an iteration.
};

/// One boundary loop of the garment and what fitting made of it.
struct FitOpening {
  std::string name;        ///< neck, sleeve_left/right, waist, cuff_left/right, hem, other.
  Vec3 center = Vec3::Zero();  ///< Fitted, in the body's frame.
  Real radius = 0;         ///< Mean distance of its vertices from the centre (m, fitted).
  std::size_t vertex_count = 0;
  bool matched = false;    ///< Drawn to a landmark (neck, a limb, the spine).
  Real error = 0;          ///< m from the centre to its landmark after fitting (0 if unmatched).
  /// The landmark's line (the neck, the limb's bones) passes through the loop.
  bool surrounds_landmark = false;
};

struct FitReport {
  Real unit_scale = 1;   ///< The units' factor applied (1 when they looked right).
  Real scale = 1;        ///< The registration's uniform scale (after the units).
  Vec3 translation = Vec3::Zero();
  std::string registration;  ///< "openings", "landmarks", "placement" or "bounds".
  int iterations = 0;
  bool settled = false;  ///< False: stopped at max_iterations.
  Real grading = 1;      ///< The rest lengths' growth factor used.
  std::size_t inside_vertices = 0;  ///< Vertices inside the body mesh after fitting.
  Real max_depth = 0;    ///< m, the deepest of them.
  Real mean_gap = 0;     ///< m, mean distance from the body of the vertices outside it.
  Real max_gap = 0;
  Real mean_stretch = 0, max_stretch = 0;  ///< |l / l_authored − 1| over the edges (after grading).
  /// Edges longer than (1 + FitSettings::max_stretch + 5 %) of their graded rest length: more
  /// than 5 % of them, or more than 2 % of the vertices inside, and the garment is too small.
  std::size_t overstretched_edges = 0;
  /// Outfits: vertices left under a garment fitted before this one (fit_outfit).
  std::size_t under_inner_vertices = 0;
  std::vector<FitOpening> openings;
  std::vector<std::string> warnings;
  double seconds = 0;
};

struct FittedGarment {
  TriangleMesh mesh;  ///< Same topology and vertex order as the input, in the body's frame.
  FitReport report;
};

/// Fits `garment` onto `body`'s bind pose. Errors: an invalid mesh or body; no registration
/// possible (no openings, or a body without recognisable landmarks, and no FitSettings::landmarks
/// or placement given); a garment still inside the body after fitting (too small: allow grading).
Result<FittedGarment> fit_garment(const Body& body, const TriangleMesh& garment, const FitSettings& settings = {});

/// The same, kept the clearance outside `inner` too: garments already fitted to this body, inner
/// first (their surfaces, normals away from the body), as fit_outfit fits each garment after the
/// first; the report counts the vertices left under them (FitReport::under_inner_vertices).
Result<FittedGarment> fit_garment(const Body& body, const TriangleMesh& garment, Span<const TriangleMesh> inner,
                                  const FitSettings& settings = {});

/// Fits an outfit, inner garment first: each is fitted against the body and kept the clearance
/// outside the garments fitted before it (their surfaces, normals away from the body). Errors
/// name the garment that could not be fitted.
Result<std::vector<FittedGarment>> fit_outfit(const Body& body, Span<const TriangleMesh> garments, const FitSettings& settings = {});

}  // namespace clothsim

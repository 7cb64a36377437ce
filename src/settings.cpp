// SPDX-License-Identifier: MIT
//
// Settings checks and the names of step warnings.
#include <cmath>
#include <iterator>

#include "clothsim/garment.h"

namespace clothsim {

Status validate_settings(const GarmentSettings& s) {
  const auto bad = [](const char* what) { return make_error(ErrorCode::kInvalidArgument, what); };
  const auto finite_ge0 = [](Real x) { return std::isfinite(x) && x >= 0; };
  if (integrator_info(s.integrator) == nullptr) return bad("integrator is not one of the registered integrators");
  if (s.substeps < 1 || s.substeps > 1000) return bad("substeps must be in [1, 1000]");
  if (s.xpbd.passes < 1 || s.xpbd.passes > 100000) return bad("xpbd.passes must be in [1, 100000]");
  if (s.implicit_euler.max_cg_iterations < 1 || s.implicit_euler.max_cg_iterations > 100000)
    return bad("implicit_euler.max_cg_iterations must be in [1, 100000]");
  if (!(std::isfinite(s.implicit_euler.cg_tolerance) && s.implicit_euler.cg_tolerance > 0))
    return bad("implicit_euler.cg_tolerance must be finite and > 0");
  if (s.fast_mass_spring.iterations < 1 || s.fast_mass_spring.iterations > 100000)
    return bad("fast_mass_spring.iterations must be in [1, 100000]");
  if (!s.gravity.allFinite()) return bad("gravity must be finite");
  if (!finite_ge0(s.linear_damping)) return bad("linear_damping must be finite and >= 0 (1/s)");
  if (!s.wind.velocity.allFinite()) return bad("wind velocity must be finite");
  if (!finite_ge0(s.wind.gust_amplitude) || !finite_ge0(s.wind.gust_frequency) || !finite_ge0(s.wind.turbulence) ||
      !(std::isfinite(s.wind.turbulence_scale) && s.wind.turbulence_scale > 0))
    return bad("wind gusts and turbulence must be finite and >= 0 (turbulence_scale > 0)");
  if (!finite_ge0(s.wind.air_density) || !finite_ge0(s.wind.drag_coefficient) || !std::isfinite(s.wind.lift_coefficient))
    return bad("wind air density and coefficients must be finite (density, drag >= 0)");
  if (!(std::isfinite(s.stiffness_scale) && s.stiffness_scale > 0)) return bad("stiffness_scale must be finite and > 0");
  if (!(s.inertia_scale >= 0 && s.inertia_scale <= 1)) return bad("inertia_scale must be in [0, 1]");
  if (!(std::isfinite(s.max_dt) && s.max_dt > 0)) return bad("max_dt must be finite and > 0");
  if (!(s.ease_in >= 0 && s.ease_in <= 10)) return bad("ease_in must be in [0, 10] s");
  if (!(s.overstretch_limit >= 0 && std::isfinite(s.overstretch_limit))) return bad("overstretch_limit must be finite and >= 0");
  if (s.overstretch_frames < 1) return bad("overstretch_frames must be >= 1");
  if (s.max_dt_splits < 1 || s.max_dt_splits > 64) return bad("max_dt_splits must be in [1, 64]");
  if (!(s.max_speed > 0)) return bad("max_speed must be > 0 (infinity disables)");
  if (!finite_ge0(s.collision.thickness)) return bad("collision.thickness must be finite and >= 0 (m)");
  if (!finite_ge0(s.collision.static_friction) || !finite_ge0(s.collision.kinetic_friction))
    return bad("collision friction must be finite and >= 0");
  if (!(std::isfinite(s.self_collision.thickness) && s.self_collision.thickness > 0))
    return bad("self_collision.thickness must be finite and > 0 (m)");
  if (!finite_ge0(s.self_collision.rest_exclusion)) return bad("self_collision.rest_exclusion must be finite and >= 0 (m; 0: 2 x thickness)");
  if (!finite_ge0(s.self_collision.friction)) return bad("self_collision.friction must be finite and >= 0");
  if (s.self_collision.substep_interval < 1) return bad("self_collision.substep_interval must be >= 1");
  if (s.self_collision.clear_interval < 1) return bad("self_collision.clear_interval must be >= 1");
  if (s.kernels != KernelPath::kAuto && s.kernels != KernelPath::kScalar && s.kernels != KernelPath::kFloat)
    return bad("kernels must be kAuto, kScalar or kFloat");
  return {};
}

int iterations(const GarmentSettings& s) {
  const IntegratorInfo* info = integrator_info(s.integrator);
  switch (info != nullptr ? info->iterations : IterationsMeaning::kNone) {
    case IterationsMeaning::kConstraintPasses: return s.xpbd.passes;
    case IterationsMeaning::kConjugateGradientCap: return s.implicit_euler.max_cg_iterations;
    case IterationsMeaning::kLocalGlobal: return s.fast_mass_spring.iterations;
    case IterationsMeaning::kNone: break;
  }
  return 1;
}

void set_iterations(GarmentSettings& s, int iterations) {
  const IntegratorInfo* info = integrator_info(s.integrator);
  switch (info != nullptr ? info->iterations : IterationsMeaning::kNone) {
    case IterationsMeaning::kConstraintPasses: s.xpbd.passes = iterations; break;
    case IterationsMeaning::kConjugateGradientCap: s.implicit_euler.max_cg_iterations = iterations; break;
    case IterationsMeaning::kLocalGlobal: s.fast_mass_spring.iterations = iterations; break;
    case IterationsMeaning::kNone: break;
  }
}

namespace {
struct WarningName {
  StepWarning warning;
  const char* name;
};
constexpr WarningName kWarningNames[] = {
    {kWarnDtClamped, "dt-clamped"},
    {kWarnDtSplit, "dt-split"},
    {kWarnExplicitUnstable, "explicit-step-above-stable-limit"},
    {kWarnUnstableReset, "unstable-reset"},
    {kWarnSpeedClamped, "speed-clamped"},
    {kWarnCollisionBackend, "collision-backend-error"},
    {kWarnSolverNotConverged, "solver-not-converged"},
    {kWarnOverstretched, "overstretched"},
};
}  // namespace

const char* to_string(StepWarning warning) {
  for (const WarningName& w : kWarningNames)
    if (w.warning == warning) return w.name;
  return "";
}

std::vector<std::string> warning_names(std::uint32_t warnings) {
  std::vector<std::string> out;
  for (const WarningName& w : kWarningNames)
    if (warnings & w.warning) out.emplace_back(w.name);
  return out;
}

}  // namespace clothsim

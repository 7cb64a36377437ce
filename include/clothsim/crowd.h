// SPDX-License-Identifier: MIT
//
// A crowd in one call: many garments (sharing assets or not), each with its own pose and dt,
// stepped across a JobSystem. Each garment is stepped by exactly one task, so the result of every
// garment is bit for bit the same for any thread count and any job system.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/garment.h"
#include "clothsim/job_system.h"

namespace clothsim {

struct CrowdMember {
  Garment* garment = nullptr;  ///< Each garment at most once per call.
  const Pose* pose = nullptr;
  Real dt = Real(1.0 / 60.0);
  StepResult result;  ///< Written by CrowdStepper::step.
};

/// Keeps the scratch of a crowd's steps, so that stepping allocates only when the crowd grows.
class CrowdStepper {
 public:
  /// Steps every member. The most expensive garments start first (cost: the garment's last step
  /// time, or its particles × substeps before it has one), which keeps the threads' loads even.
  /// Errors, before anything is stepped: a null garment or pose, or a garment listed twice.
  Status step(Span<CrowdMember> members, JobSystem& jobs);

 private:
  std::vector<std::uint32_t> m_order;
  std::vector<double> m_cost;
  std::vector<const Garment*> m_seen;
};

}  // namespace clothsim

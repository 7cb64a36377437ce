// SPDX-License-Identifier: MIT
//
// CrowdStepper: validates the members, orders them by cost (largest first) and hands one task
// per garment to the job system.
#include "clothsim/crowd.h"

#include <algorithm>
#include <numeric>

namespace clothsim {

namespace {

struct CrowdBatch {
  CrowdMember* members;
  const std::uint32_t* order;
};

void step_member(void* context, std::size_t index) {
  const CrowdBatch& batch = *static_cast<const CrowdBatch*>(context);
  CrowdMember& m = batch.members[batch.order[index]];
  m.result = m.garment->step(*m.pose, m.dt);
}

// The last step's measured time, else a count of the work a step does.
double step_cost(const Garment& g) {
  const double measured = g.timings().total_us;
  if (measured > 0) return measured;
  return double(g.asset().network.particle_count()) * double(g.settings().substeps) * 1e-3;
}

}  // namespace

Status CrowdStepper::step(Span<CrowdMember> members, JobSystem& jobs) {
  const std::size_t n = members.size();
  m_seen.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (members[i].garment == nullptr || members[i].pose == nullptr)
      return make_error(ErrorCode::kInvalidArgument, "CrowdStepper::step: member " + std::to_string(i) + " has no garment or no pose");
    m_seen.push_back(members[i].garment);
  }
  std::sort(m_seen.begin(), m_seen.end());
  if (std::adjacent_find(m_seen.begin(), m_seen.end()) != m_seen.end())
    return make_error(ErrorCode::kInvalidArgument, "CrowdStepper::step: a garment is listed twice (one garment is not thread-safe)");

  m_cost.resize(n);
  m_order.resize(n);
  for (std::size_t i = 0; i < n; ++i) m_cost[i] = step_cost(*members[i].garment);
  std::iota(m_order.begin(), m_order.end(), 0u);
  // std::sort, not stable_sort, which allocates; ties by index.
  std::sort(m_order.begin(), m_order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return m_cost[a] != m_cost[b] ? m_cost[a] > m_cost[b] : a < b; });
  CrowdBatch batch{members.data(), m_order.data()};
  jobs.parallel_for(n, &step_member, &batch);
  return {};
}

}  // namespace clothsim

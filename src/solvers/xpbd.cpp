// SPDX-License-Identifier: MIT
//
// XPBD (Macklin, Müller, Chentanez 2016) with small steps (Macklin et al. 2019): compliance
// α = 1/k, so stiffness means the same at any frame rate or substep count.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "detail/dihedral.h"
#include "detail/simd_lanes.h"
#include "solvers/solver.h"
#include "stages/stages.h"

namespace clothsim::detail {

namespace {

// Gauss–Seidel order with independent neighbours: constraints are greedily coloured so that no two
// of one colour share a particle, and run block by block of 256 particles (dynamic particles are
// spatially clustered), colour by colour within a block. Consecutive constraints then do not wait
// on each other's writes, so the CPU overlaps their square roots and divisions (sorted by particle
// alone, each waited on the one before: 2.3× slower), and a block's particles stay in cache.
// The runs of one block and colour share no particle, so they can be projected four at a time
// with the result of one by one, except in the overflow colour (a particle in more than 63
// constraints), which the greedy colouring fills without that guarantee.
constexpr int kOverflowColour = 63;
constexpr std::uint32_t kNoPart = ~0u;

// Splits the dynamic particles into `parts` (> 1) groups of equal size that can be projected at once.
// Particles hanging from the same pins go together (sorted by where their tether's anchor is,
// along the widest of x, y, z: a flag's columns, a skirt's slices), so each part keeps the sweep
// outward from the pins whole; untethered particles go by their own rest position.
std::vector<std::uint32_t> partition_particles(const SpringNetwork& net, std::size_t parts) {
  const std::size_t nd = net.dynamic_count;
  std::vector<std::uint32_t> part(net.particle_count(), kNoPart);
  std::vector<Eigen::Vector3d> key(nd);
  for (std::size_t p = 0; p < nd; ++p) key[p] = net.rest_positions[p].cast<double>();
  for (const Tether& t : net.tethers)
    if (t.particle < nd) key[t.particle] = net.rest_positions[t.anchor].cast<double>();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), spread = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& k : key) mean += k / double(nd);
  for (const Eigen::Vector3d& k : key) spread += (k - mean).cwiseAbs2();
  Eigen::Index axis_index = 0;  // the widest of x, y, z: exact, and enough for slices
  spread.maxCoeff(&axis_index);
  std::vector<std::uint32_t> order(nd);
  for (std::size_t p = 0; p < nd; ++p) order[p] = static_cast<std::uint32_t>(p);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key[a][axis_index] < key[b][axis_index]; });
  for (std::size_t k = 0; k < nd; ++k) part[order[k]] = static_cast<std::uint32_t>(k * parts / nd);
  return part;
}

// The part whose pass projects each constraint: its dynamic ends' part, or `parts` for the
// constraints between parts (projected after them, in the same sweep order). Kinematic ends are
// read, never written, in a pass split into parts (kPinnedRun), so any number of parts may read
// the same pin. (Tried: the constraints between parts projected inside the even parts' sweep,
// the odd parts after: no lower strain at the seams, and a second hand-over a pass.)
std::vector<std::uint32_t> constraint_groups(const std::vector<DistanceConstraint>& constraints, const std::vector<std::uint32_t>& part,
                                             std::uint32_t parts) {
  std::vector<std::uint32_t> group(constraints.size());
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const std::uint32_t pa = part[constraints[i].a], pb = part[constraints[i].b];
    const std::uint32_t g = pa == kNoPart ? pb : (pb == kNoPart || pb == pa ? pa : parts);
    group[i] = g == kNoPart ? parts : g;
  }
  return group;
}

// `pinned`: per constraint, whether it must not write its kinematic end (a pass in parts).
void order_by_colour(const std::vector<DistanceConstraint>& constraints, std::size_t particles, const std::vector<std::uint32_t>& band,
                     const std::vector<std::uint32_t>& group, const std::vector<std::uint8_t>& pinned, std::uint32_t parts,
                     XpbdLayout& out) {
  std::vector<std::uint64_t> used(particles, 0);  // colours (< 63) already touching each particle
  std::vector<std::uint8_t> colour(constraints.size(), kOverflowColour);
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const std::uint64_t taken = used[constraints[i].a] | used[constraints[i].b];
    int c = 0;
    while (c < kOverflowColour && (taken >> c) & 1u) ++c;
    colour[i] = static_cast<std::uint8_t>(c);
    used[constraints[i].a] |= std::uint64_t(1) << c;
    used[constraints[i].b] |= std::uint64_t(1) << c;
  }
  std::vector<std::uint32_t>& order = out.order;
  order.resize(constraints.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  const auto block = [&](std::size_t i) { return band.empty() ? constraints[i].a >> 8 : std::min(band[constraints[i].a], band[constraints[i].b]); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    if (group[p] != group[q]) return group[p] < group[q];
    if (block(p) != block(q)) return block(p) < block(q);
    if (pinned[p] != pinned[q]) return pinned[p] > pinned[q];  // the pins pull first
    return colour[p] != colour[q] ? colour[p] < colour[q] : constraints[p].a < constraints[q].a;
  });
  out.constraints.resize(constraints.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    out.constraints[i] = constraints[order[i]];
    const std::size_t k = order[i];
    const std::size_t j = i == 0 ? 0 : order[i - 1];
    if (i == 0 || group[k] != group[j] || block(k) != block(j) || pinned[k] != pinned[j] || colour[k] != colour[j]) {
      while (out.part_run_begin.size() <= std::min<std::size_t>(group[k], parts))
        out.part_run_begin.push_back(static_cast<std::uint32_t>(out.run_begin.size()));
      out.run_begin.push_back(static_cast<std::uint32_t>(i));
      out.run_kind.push_back(pinned[k] ? kPinnedRun : colour[k] != kOverflowColour ? kIndependentRun : kSequentialRun);
    }
  }
  while (out.part_run_begin.size() <= parts) out.part_run_begin.push_back(static_cast<std::uint32_t>(out.run_begin.size()));
  out.run_begin.push_back(static_cast<std::uint32_t>(order.size()));
}

// A run of a multiple of four constraints needs no one-by-one tail (the double kernel takes four
// at a time, the float one eight, then four). Level by level, a run's last count % 4 constraints
// move to the next run where they may: none of the later constraints that share a particle with
// one (the next one at each of its ends) is in that next run. Moving a constraint later keeps it
// after everything it depends on and before what depends on it, so the pass computes the same
// bits. (To multiples of eight instead: float 1 % faster still, double 3 % slower.) `next` is
// scratch of two per constraint, `later` one per particle, all ~0u (and left so).
void fill_runs_to_fours(const std::vector<DistanceConstraint>& constraints, std::uint32_t first, std::uint32_t last, std::uint32_t levels,
                        std::vector<std::uint32_t>& depth, std::vector<std::uint32_t>& next, std::vector<std::uint32_t>& later) {
  constexpr std::uint32_t kNone = ~0u;
  for (std::uint32_t i = last; i-- > first;) {
    const DistanceConstraint& c = constraints[i];
    next[2 * i] = later[c.a];
    next[2 * i + 1] = later[c.b];
    later[c.a] = later[c.b] = i;
  }
  for (std::uint32_t i = first; i < last; ++i) later[constraints[i].a] = later[constraints[i].b] = kNone;
  std::vector<std::vector<std::uint32_t>> level(levels);
  for (std::uint32_t i = first; i < last; ++i) level[depth[i]].push_back(i);
  for (std::uint32_t l = 0; l + 1 < levels; ++l) {
    std::size_t extra = level[l].size() % 4;
    for (std::size_t k = level[l].size(); extra > 0 && k-- > 0;) {
      const std::uint32_t i = level[l][k];
      const auto clear = [&](std::uint32_t j) { return j == kNone || depth[j] > l + 1; };
      if (!clear(next[2 * i]) || !clear(next[2 * i + 1])) continue;
      depth[i] = l + 1;
      level[l + 1].push_back(i);
      level[l].erase(level[l].begin() + static_cast<std::ptrdiff_t>(k));
      --extra;
    }
  }
}

// Each stretch of runs between pinned runs, within each part and the seams, regrouped into the
// fewest runs that give the same bits: a constraint moves to the run after the last one that
// touches one of its particles (its depth in the pass's dependency order). Projections of
// constraints with no particle in common commute exactly, so the pass computes the same thing,
// with 233 runs instead of 416 on s1-flag-32: a shorter chain of runs, each waiting on the one
// before, and longer runs for the eight-wide kernel, which fill_runs_to_fours then makes
// multiples of four where it can (43 of the flag's 5735 constraints left one by one, from 339).
void regroup_by_depth(std::size_t particles, XpbdLayout& out) {
  std::vector<std::uint32_t> order, run_begin, part_run_begin;
  std::vector<DistanceConstraint> constraints;
  std::vector<std::uint8_t> run_kind;
  std::vector<std::uint32_t> depth(out.constraints.size()), reached(particles, 0);  // per particle: 1 + its last constraint's depth
  std::vector<std::uint32_t> moved;  // a stretch's constraints, by depth
  std::vector<std::uint32_t> next(2 * out.constraints.size()), later(particles, ~0u);  // fill_runs_to_fours' scratch
  const auto append = [&](std::uint32_t i) {
    order.push_back(out.order[i]);
    constraints.push_back(out.constraints[i]);
  };
  const std::size_t runs = out.run_begin.size() - 1;
  std::size_t r = 0;
  for (std::size_t p = 0; p < out.part_run_begin.size(); ++p) {  // the parts, then the seams
    part_run_begin.push_back(static_cast<std::uint32_t>(run_begin.size()));
    const std::size_t part_end = p + 1 < out.part_run_begin.size() ? out.part_run_begin[p + 1] : runs;
    while (r < part_end) {
      if (out.run_kind[r] == kPinnedRun) {
        run_begin.push_back(static_cast<std::uint32_t>(constraints.size()));
        run_kind.push_back(kPinnedRun);
        for (std::uint32_t i = out.run_begin[r]; i < out.run_begin[r + 1]; ++i) append(i);
        ++r;
        continue;
      }
      // A stretch [first, r) of runs that are not pinned.
      const std::uint32_t first = out.run_begin[r];
      while (r < part_end && out.run_kind[r] != kPinnedRun) ++r;
      const std::uint32_t last = out.run_begin[r];
      moved.clear();
      std::uint32_t levels = 0;
      for (std::uint32_t i = first; i < last; ++i) {
        const DistanceConstraint& c = out.constraints[i];
        depth[i] = std::max(reached[c.a], reached[c.b]);
        reached[c.a] = reached[c.b] = depth[i] + 1;
        levels = std::max(levels, depth[i] + 1);
        moved.push_back(i);
      }
      for (std::uint32_t i = first; i < last; ++i) reached[out.constraints[i].a] = reached[out.constraints[i].b] = 0;
      fill_runs_to_fours(out.constraints, first, last, levels, depth, next, later);
      std::stable_sort(moved.begin(), moved.end(), [&](std::uint32_t a, std::uint32_t b) { return depth[a] < depth[b]; });
      for (std::size_t k = 0; k < moved.size(); ++k) {
        if (k == 0 || depth[moved[k]] != depth[moved[k - 1]]) {
          run_begin.push_back(static_cast<std::uint32_t>(constraints.size()));
          run_kind.push_back(kIndependentRun);
        }
        append(moved[k]);
      }
    }
  }
  run_begin.push_back(static_cast<std::uint32_t>(constraints.size()));
  out.order = std::move(order);
  out.constraints = std::move(constraints);
  out.run_begin = std::move(run_begin);
  out.run_kind = std::move(run_kind);
  out.part_run_begin = std::move(part_run_begin);
}

}  // namespace

XpbdLayout cook_xpbd_layout(const SpringNetwork& net, const std::vector<Spring>& springs) {
  std::vector<DistanceConstraint> constraints;
  constraints.reserve(springs.size());
  for (const Spring& s : springs) constraints.push_back({s.a, s.b, s.rest_length, 1 / s.stiffness});
  // Sweep outward from the pins: a correction travels a whole hanging column in one pass.
  std::vector<std::uint32_t> band;
  if (!net.tethers.empty()) {
    Real spacing = 0;
    for (const Spring& sp : net.structural) spacing += sp.rest_length / Real(net.structural.size());
    band.assign(net.particle_count(), 0);
    for (const Tether& t : net.tethers) {
      const double hops = spacing > 0 ? static_cast<double>(t.max_length) / spacing : 0;  // clamped before the cast
      band[t.particle] = 1 + static_cast<std::uint32_t>(std::clamp(hops, 0.0, 1e6));
    }
  }
  // As many parts as asked, of at least kParticlesPerPart dynamic particles each.
  const std::uint32_t parts = static_cast<std::uint32_t>(
      std::clamp<std::size_t>(std::min<std::size_t>(net.solver_parts, net.dynamic_count / kParticlesPerPart), 1, 64));
  std::vector<std::uint32_t> group(constraints.size(), 0);
  std::vector<std::uint8_t> pinned(constraints.size(), 0);
  if (parts > 1) {
    group = constraint_groups(constraints, partition_particles(net, parts), parts);
    for (std::size_t i = 0; i < constraints.size(); ++i)
      pinned[i] = constraints[i].a >= net.dynamic_count || constraints[i].b >= net.dynamic_count;
  }
  XpbdLayout out;
  order_by_colour(constraints, net.particle_count(), band, group, pinned, parts, out);
  regroup_by_depth(net.particle_count(), out);
  out.inv_mass.assign(net.inv_mass.begin(), net.inv_mass.end());
  return out;
}

void derive_xpbd_part_members(const SpringNetwork& net, bool tethers_independent, XpbdLayout& layout) {
  const std::size_t nd = net.dynamic_count, parts = layout.part_count();
  std::vector<std::uint32_t> owner(nd, 0);
  for (std::size_t p = 0; p < parts; ++p)
    for (std::uint32_t r = layout.part_run_begin[p]; r < layout.part_run_begin[p + 1]; ++r)
      for (std::uint32_t i = layout.run_begin[r]; i < layout.run_begin[r + 1]; ++i)
        for (std::uint32_t q : {layout.constraints[i].a, layout.constraints[i].b})
          if (q < nd) owner[q] = static_cast<std::uint32_t>(p);
  // Bucketed in ascending order: each part's particles and tethers keep the network's order.
  layout.part_particle_begin.assign(parts + 1, 0);
  for (std::size_t q = 0; q < nd; ++q) ++layout.part_particle_begin[owner[q] + 1];
  for (std::size_t p = 0; p < parts; ++p) layout.part_particle_begin[p + 1] += layout.part_particle_begin[p];
  layout.part_particles.resize(nd);
  std::vector<std::uint32_t> next(layout.part_particle_begin.begin(), layout.part_particle_begin.end() - 1);
  for (std::size_t q = 0; q < nd; ++q) layout.part_particles[next[owner[q]]++] = static_cast<std::uint32_t>(q);
  layout.part_tethers.clear();
  layout.part_tether_begin.assign(parts + 1, 0);
  if (!tethers_independent) return;
  for (std::size_t p = 0; p < parts; ++p) {
    for (const Tether& t : net.tethers)
      if (owner[t.particle] == p) layout.part_tethers.push_back(t);
    layout.part_tether_begin[p + 1] = static_cast<std::uint32_t>(layout.part_tethers.size());
  }
}

namespace {

class XpbdSolver : public Solver {
 public:
  // The per-constraint caches are written by prepare() before they are read: allocated, not filled.
  XpbdSolver(const SpringNetwork& net, const XpbdLayout& layout)
      : m_layout(layout),
        m_wide(avx2_kernels_available()),
        m_alpha(new SReal[layout.constraints.size()]),
        m_inv_denominator(new SReal[layout.constraints.size()]),
        m_multipliers(layout.constraints.size() + net.dihedral.size()),
        m_clamped(layout.part_count(), 0) {}

  // XPBD's multipliers are needed from a second pass on, or by dihedral bending (each substep
  // that uses them zeroes them first).
  void configure(const GarmentSettings& settings) override {
    if (!m_lambda && (settings.xpbd.passes > 1 || m_multipliers > m_layout.constraints.size()))
      m_lambda.reset(new SReal[m_multipliers]);
    if (settings.kernels == KernelPath::kFloat && m_xf.empty()) {
      const std::size_t nc = m_layout.constraints.size();
      m_xf.resize(m_inv_mass.size());
      m_rest_f.reset(new float[nc]);
      m_alpha_f.reset(new float[nc]);
      m_inv_denominator_f.reset(new float[nc]);
      m_lambda_f.reset(new float[nc]);
      for (std::size_t i = 0; i < nc; ++i) m_rest_f[i] = m_layout.constraints[i].rest;
      m_prepared_h = -1;  // prepare() fills the float copies too from now on
    }
  }

  // Each part's task predicts its particles and projects its runs' first pass; the constraints
  // between parts and the further passes follow; then each part's task finishes its particles
  // (velocity, tethers, speed clamp). A part's particles are touched by no other part's runs, so
  // any number of threads gives the bits of one, and the particle loops are shared too.
  void substep(const SubstepContext& c) override {
    const SpringNetwork& net = *c.network;
    const SReal h = c.h;
    m_kernels = c.settings->kernels;
    // The float passes need no hinge (dihedral bending stays in double) and a constraint.
    const bool in_float = m_kernels == KernelPath::kFloat && !m_xf.empty() && net.dihedral.empty() && !m_layout.constraints.empty();
    // The limits stage's tethers and speed clamp move into the last loop when they are
    // independent per particle, and the clamp only when no other limit comes between them.
    projected_tethers = c.cooked->tethers_independent;
    clamped_speeds = projected_tethers && c.cooked->limited.empty();
    finish_kinematic(c);  // kinematic particles at their end targets while constraints are solved
    // Float positions relative to a point of the cloth, not to the frame's origin: their
    // resolution is then the garment's size × 6e-8 wherever the garment is.
    const SVec3 origin = in_float ? c.x_start[0] : SVec3::Zero();
    if (in_float)
      for (std::size_t p = net.dynamic_count; p < m_xf.size(); ++p) m_xf[p] = to_float(c.x[p] - origin, m_inv_mass[p]);
    prepare(h, c.settings->stiffness_scale);
    const int passes = c.settings->xpbd.passes;
    const bool lambda = passes > 1 || !net.dihedral.empty();  // small steps: else λ is 0 in the only pass
    const std::vector<std::uint32_t>& part_runs = m_layout.part_run_begin;
    const std::vector<std::uint32_t>& runs = m_layout.run_begin;
    const std::size_t parts = m_layout.part_count();
    if (lambda) zero_multipliers(in_float, runs[part_runs[parts]], m_multipliers);  // the seams' and the hinges'
    for_each_part(c.jobs, [&](std::size_t p) {
      if (lambda) zero_multipliers(in_float, runs[part_runs[p]], runs[part_runs[p + 1]]);
      predict(c, p, origin, in_float);
      project_range(in_float, lambda, c.x, part_runs[p], part_runs[p + 1]);
    });
    project_range(in_float, lambda, c.x, part_runs[parts], runs.size() - 1);
    if (!net.dihedral.empty()) project_bending(net, c.x, h, c.settings->stiffness_scale);
    for (int it = 1; it < passes; ++it) {
      in_parts(c.jobs, [&](std::size_t first, std::size_t last) { project_range(in_float, true, c.x, first, last); });
      if (!net.dihedral.empty()) project_bending(net, c.x, h, c.settings->stiffness_scale);
    }
    for_each_part(c.jobs, [&](std::size_t p) { m_clamped[p] = finish(c, p, origin, in_float); });
    speeds_clamped = 0;
    for (std::size_t p = 0; p < parts; ++p) speeds_clamped += m_clamped[p];
  }

 private:
  // f(p) for every part: with threads, one task per thread, each a fixed share of the parts (on
  // the ThreadPool, the same thread every time, so a part's particles stay in one core's cache);
  // else in turn.
  template <class F>
  void for_each_part(JobSystem* jobs, const F& f) {
    const std::size_t parts = m_layout.part_count();
    const std::size_t tasks = parts > 1 && shares_work(jobs) ? std::min<std::size_t>(parts, jobs->thread_count()) : 1;
    for_each_task(jobs, tasks, [&](std::size_t t) {
      for (std::size_t p = t * parts / tasks; p < (t + 1) * parts / tasks; ++p) f(p);
    });
  }

  // λ = 0 for multipliers [first, last) (constraints in layout order, then hinges; in float,
  // constraints only).
  void zero_multipliers(bool in_float, std::size_t first, std::size_t last) {
    if (in_float)
      std::fill(m_lambda_f.get() + first, m_lambda_f.get() + std::min(last, m_layout.constraints.size()), 0.0f);
    else
      std::fill(m_lambda.get() + first, m_lambda.get() + last, SReal(0));
  }

  // The predicted positions of part p's particles (in float, the float copies only: the passes
  // start from those).
  void predict(const SubstepContext& c, std::size_t part, const SVec3& origin, bool in_float) {
    const SReal h = c.h;
    const SReal damping_factor = 1 / (1 + c.settings->linear_damping * h);  // implicit, on the old velocity only
    const std::uint32_t* q = m_layout.part_particles.data();
    const std::uint32_t first = m_layout.part_particle_begin[part], last = m_layout.part_particle_begin[part + 1];
    SVec3* x = c.x;  // locals: through the context, every store would reload them
    SVec3* v = c.v;
    if (in_float) {
      FloatPoint* xf = m_xf.data();
      std::uint32_t k = first;
#if defined(CLOTHSIM_AVX2_KERNELS)
      if (m_wide && contiguous(first, last)) k += predict_wide<true>(c, q[first], last - first, origin, damping_factor);
#endif
      for (; k < last; ++k) {
        const std::uint32_t p = q[k];
        v[p] = v[p] * damping_factor + h * external_acceleration(c, p);
        xf[p] = to_float(x[p] + h * v[p] - origin, m_inv_mass[p]);
      }
      return;
    }
    std::uint32_t k = first;
#if defined(CLOTHSIM_AVX2_KERNELS)
    if (wide_in_double() && contiguous(first, last)) k += predict_wide<false>(c, q[first], last - first, origin, damping_factor);
#endif
    for (; k < last; ++k) {
      const std::uint32_t p = q[k];
      v[p] = v[p] * damping_factor + h * external_acceleration(c, p);
      x[p] += h * v[p];
    }
  }

  // Part p's particles after the passes: the velocity that took them there, then (when this
  // solver does them) the tethers and the speed clamp. Returns how many speeds it clamped.
  std::uint32_t finish(const SubstepContext& c, std::size_t part, const SVec3& origin, bool in_float) {
    const SReal inv_h = 1 / c.h;
    const SReal vmax = c.settings->max_speed;
    const std::uint32_t* q = m_layout.part_particles.data();
    const std::uint32_t first = m_layout.part_particle_begin[part], last = m_layout.part_particle_begin[part + 1];
    const Tether* tethers = m_layout.part_tethers.data() + m_layout.part_tether_begin[part];
    const std::size_t tether_count = m_layout.part_tether_begin[part + 1] - m_layout.part_tether_begin[part];
    SVec3* x = c.x;
    SVec3* v = c.v;
    const SVec3* x_start = c.x_start;
    std::uint32_t clamped = 0;
    if (in_float) {
      // In float, a tether moves the float copy; the velocity then includes its Δx/h.
      if (projected_tethers) project_tethers_f(tethers, tether_count);
      const FloatPoint* xf = m_xf.data();
      std::uint32_t k = first;
#if defined(CLOTHSIM_AVX2_KERNELS)
      if (m_wide && contiguous(first, last)) {
        const std::size_t done = finish_wide_f(c, q[first], last - first, origin, inv_h);
        if (clamped_speeds) clamped += clamp_speeds_wide(v + q[first], done, vmax);
        k += static_cast<std::uint32_t>(done);
      }
#endif
      for (; k < last; ++k) {
        const std::uint32_t p = q[k];
        x[p] = origin + SVec3(xf[p].x, xf[p].y, xf[p].z);
        v[p] = (x[p] - x_start[p]) * inv_h;
        if (clamped_speeds) clamped += clamp_speed(v[p], vmax);
      }
      return clamped;
    }
    // In double, the limits stage's order and arithmetic per particle: the same bits.
    std::size_t done = 0;  // particles [first, first + done) four at a time
#if defined(CLOTHSIM_AVX2_KERNELS)
    if (wide_in_double() && contiguous(first, last)) done = velocities_wide(c, q[first], last - first, inv_h);
#endif
    for (std::uint32_t k = first + static_cast<std::uint32_t>(done); k < last; ++k) {
      const std::uint32_t p = q[k];
      v[p] = (x[p] - x_start[p]) * inv_h;
    }
    if (projected_tethers) project_tethers(tethers, tether_count, wide_in_double(), inv_h, x, v);
    if (!clamped_speeds) return clamped;
#if defined(CLOTHSIM_AVX2_KERNELS)
    if (done > 0) clamped += clamp_speeds_wide(v + q[first], done, vmax);
#endif
    for (std::uint32_t k = first + static_cast<std::uint32_t>(done); k < last; ++k) clamped += clamp_speed(v[q[k]], vmax);
    return clamped;
  }

  // One Gauss–Seidel pass over runs [first, last) in the kernel path's precision; with lambda,
  // XPBD's accumulated multipliers (without: every λ is 0, as in the first pass of a substep).
  void project_range(bool in_float, bool lambda, SVec3* x, std::size_t first, std::size_t last) {
    if (m_layout.constraints.empty()) return;  // x may be null
    if (in_float)
      lambda ? project_runs_f<true>(first, last) : project_runs_f<false>(first, last);
    else
      lambda ? project_runs<true>(x, first, last) : project_runs<false>(x, first, last);
  }

  // α̃ = α / h² and 1 / (w_a + w_b + α̃) per constraint, recomputed only when h or the scale changes.
  void prepare(SReal h, Real scale) {
    if (h == m_prepared_h && scale == m_prepared_scale) return;
    const SReal inv_h2 = 1 / (h * h);
    for (std::size_t i = 0; i < m_layout.constraints.size(); ++i) {
      const DistanceConstraint& k = m_layout.constraints[i];
      const SReal alpha = SReal(k.compliance) / SReal(scale) * inv_h2;
      m_alpha[i] = alpha;
      m_inv_denominator[i] = 1 / (m_inv_mass[k.a] + m_inv_mass[k.b] + alpha);
    }
    if (m_alpha_f)
      for (std::size_t i = 0; i < m_layout.constraints.size(); ++i) {
        m_alpha_f[i] = static_cast<float>(m_alpha[i]);
        m_inv_denominator_f[i] = static_cast<float>(m_inv_denominator[i]);
      }
    m_prepared_h = h;
    m_prepared_scale = scale;
  }

  // runs(first, last) over the layout: the parts (at once, with threads), then the constraints
  // between them.
  template <class Runs>
  void in_parts(JobSystem* jobs, const Runs& runs) {
    const std::vector<std::uint32_t>& part = m_layout.part_run_begin;
    for_each_part(jobs, [&](std::size_t p) { runs(part[p], part[p + 1]); });
    runs(part[m_layout.part_count()], m_layout.run_begin.size() - 1);
  }

  // Runs [first, last) in order.
  template <bool kLambda>
  void project_runs(SVec3* x, std::size_t first, std::size_t last) {
#if defined(CLOTHSIM_AVX2_KERNELS)
    if (wide_in_double()) {  // kFloat with hinges runs here too
      static_assert(sizeof(SVec3) == 3 * sizeof(double), "particles as packed xyz triples");
      project_wide<kLambda>(x[0].data(), first, last);
      return;
    }
#endif
    for (std::size_t r = first; r < last; ++r) project_run_one_by_one<kLambda>(x, r, m_layout.run_begin[r]);
  }

  // The constraints of run r from i on, one at a time.
  template <bool kLambda>
  void project_run_one_by_one(SVec3* x, std::size_t r, std::size_t i) {
    const std::size_t end = m_layout.run_begin[r + 1];
    if (m_layout.run_kind[r] == kPinnedRun)
      for (; i < end; ++i) project_one<kLambda, true>(x, i);
    else
      for (; i < end; ++i) project_one<kLambda, false>(x, i);
  }

  // kPinned: a kinematic end is left unwritten (its inverse mass is 0: the same bits otherwise).
  template <bool kLambda, bool kPinned = false>
  void project_one(SVec3* x, std::size_t i) {
    const DistanceConstraint& ci = m_layout.constraints[i];
    const SVec3 d = x[ci.b] - x[ci.a];
    const SReal l2 = d.squaredNorm();
    if (!(l2 > 1e-24)) return;
    const SReal l = std::sqrt(l2);
    const SReal dl = (SReal(ci.rest) - l - (kLambda ? m_alpha[i] * m_lambda[i] : 0)) * m_inv_denominator[i];
    if (kLambda) m_lambda[i] += dl;
    const SVec3 corr = d * (dl / l);
    if (!kPinned || m_inv_mass[ci.a] != 0) x[ci.a] -= m_inv_mass[ci.a] * corr;
    if (!kPinned || m_inv_mass[ci.b] != 0) x[ci.b] += m_inv_mass[ci.b] * corr;
  }

#if defined(CLOTHSIM_AVX2_KERNELS)
  // The same arithmetic as project_one, lane by lane in the same order (no fused multiply-add),
  // four constraints of a run at a time: the same bits as the scalar pass.
  template <bool kLambda>
  __attribute__((target("avx2"))) void project_wide(double* x, std::size_t first, std::size_t last) {
    // Every array read through a local pointer: the intrinsic stores below may alias anything, so
    // members would be reloaded after each store.
    const DistanceConstraint* k = m_layout.constraints.data();
    const double* w = m_inv_mass.data();
    const std::uint32_t* runs = m_layout.run_begin.data();
    const std::uint8_t* kind = m_layout.run_kind.data();
    const double* alpha = m_alpha.get();
    const double* inv_denominator = m_inv_denominator.get();
    double* lambda = m_lambda.get();
    for (std::size_t r = first; r < last; ++r) {
      std::size_t i = runs[r];
      const std::size_t end = runs[r + 1];
      const std::uint8_t run_kind = kind[r];
      for (; run_kind == kIndependentRun && i + 4 <= end; i += 4) {
        double* pa[4] = {x + 3 * std::size_t(k[i].a), x + 3 * std::size_t(k[i + 1].a), x + 3 * std::size_t(k[i + 2].a),
                         x + 3 * std::size_t(k[i + 3].a)};
        double* pb[4] = {x + 3 * std::size_t(k[i].b), x + 3 * std::size_t(k[i + 1].b), x + 3 * std::size_t(k[i + 2].b),
                         x + 3 * std::size_t(k[i + 3].b)};
        __m256d xa, ya, za, xb, yb, zb;
        load_lanes(pa, xa, ya, za);
        load_lanes(pb, xb, yb, zb);
        const __m256d dx = _mm256_sub_pd(xb, xa), dy = _mm256_sub_pd(yb, ya), dz = _mm256_sub_pd(zb, za);
        const __m256d l2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
        if (_mm256_movemask_pd(_mm256_cmp_pd(l2, _mm256_set1_pd(1e-24), _CMP_GT_OQ)) != 0xF) {
          for (std::size_t j = i; j < i + 4; ++j) project_one<kLambda>(reinterpret_cast<SVec3*>(x), j);  // a degenerate one
          continue;
        }
        const __m256d l = _mm256_sqrt_pd(l2);
        const __m256d rest = _mm256_set_pd(k[i + 3].rest, k[i + 2].rest, k[i + 1].rest, k[i].rest);
        __m256d dl = _mm256_sub_pd(rest, l);
        if (kLambda) dl = _mm256_sub_pd(dl, _mm256_mul_pd(_mm256_loadu_pd(alpha + i), _mm256_loadu_pd(lambda + i)));
        dl = _mm256_mul_pd(dl, _mm256_loadu_pd(inv_denominator + i));
        if (kLambda) _mm256_storeu_pd(lambda + i, _mm256_add_pd(_mm256_loadu_pd(lambda + i), dl));
        const __m256d s = _mm256_div_pd(dl, l);
        const __m256d cx = _mm256_mul_pd(dx, s), cy = _mm256_mul_pd(dy, s), cz = _mm256_mul_pd(dz, s);
        const __m256d wa = _mm256_set_pd(w[k[i + 3].a], w[k[i + 2].a], w[k[i + 1].a], w[k[i].a]);
        const __m256d wb = _mm256_set_pd(w[k[i + 3].b], w[k[i + 2].b], w[k[i + 1].b], w[k[i].b]);
        store_lanes(pa, _mm256_sub_pd(xa, _mm256_mul_pd(wa, cx)), _mm256_sub_pd(ya, _mm256_mul_pd(wa, cy)),
                    _mm256_sub_pd(za, _mm256_mul_pd(wa, cz)));
        store_lanes(pb, _mm256_add_pd(xb, _mm256_mul_pd(wb, cx)), _mm256_add_pd(yb, _mm256_mul_pd(wb, cy)),
                    _mm256_add_pd(zb, _mm256_mul_pd(wb, cz)));
      }
      // The run's rest (fewer than four, or a run that is not independent), inline: the call
      // and its reloads cost more than the tail on a small cloth.
      SVec3* xs = reinterpret_cast<SVec3*>(x);
      if (run_kind == kPinnedRun)
        for (; i < end; ++i) project_one<kLambda, true>(xs, i);
      else
        for (; i < end; ++i) project_one<kLambda, false>(xs, i);
    }
  }
#endif

  // The double kernels' AVX2 paths run: this CPU has them and the settings do not ask for kScalar.
  bool wide_in_double() const { return m_wide && m_kernels != KernelPath::kScalar; }

  // Part particles [first, last) are consecutive particles (one part: all of them).
  bool contiguous(std::uint32_t first, std::uint32_t last) const {
    const std::uint32_t* q = m_layout.part_particles.data();
    return last > first && q[last - 1] - q[first] == last - 1 - first;  // ascending, so no gap
  }

#if defined(CLOTHSIM_AVX2_KERNELS)
  // Four particles as three rows of four doubles, their coordinates in memory order: coordinate
  // i is axis i % 3, so a per-axis constant is one of these three rows.
  __attribute__((target("avx2"))) static void axis_rows(const SVec3& a, __m256d rows[3]) {
    rows[0] = _mm256_setr_pd(a.x(), a.y(), a.z(), a.x());
    rows[1] = _mm256_setr_pd(a.y(), a.z(), a.x(), a.y());
    rows[2] = _mm256_setr_pd(a.z(), a.x(), a.y(), a.z());
  }

  // predict on particles [p, p + count), four at a time, the same operations per coordinate:
  // the same bits. In float (kFloat) the predicted positions go to the float copies, relative to
  // `origin`, and x is left alone. Returns how many it did.
  template <bool kFloat>
  __attribute__((target("avx2"))) std::size_t predict_wide(const SubstepContext& c, std::size_t p, std::size_t count, const SVec3& origin,
                                                            SReal damping) {
    double* v = c.v[p].data();
    double* x = c.x[p].data();
    const double* acc = c.acceleration != nullptr ? c.acceleration[p].data() : nullptr;
    const double* w = m_inv_mass.data() + p;
    FloatPoint* xf = m_xf.data() + p;
    __m256d gravity[3], from[3];
    axis_rows(c.settings->gravity.cast<SReal>(), gravity);
    axis_rows(origin, from);
    const __m256d h = _mm256_set1_pd(c.h), d = _mm256_set1_pd(damping);
    std::size_t n = 0;
    for (; n + 4 <= count; n += 4, v += 12, x += 12, acc = acc != nullptr ? acc + 12 : nullptr) {
      __m128 f[3];  // in float: x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3
      for (int k = 0; k < 3; ++k) {
        const __m256d a = acc != nullptr ? _mm256_loadu_pd(acc + 4 * k) : gravity[k];
        const __m256d vk = _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(v + 4 * k), d), _mm256_mul_pd(h, a));
        _mm256_storeu_pd(v + 4 * k, vk);
        const __m256d xk = _mm256_add_pd(_mm256_loadu_pd(x + 4 * k), _mm256_mul_pd(h, vk));
        if (kFloat)
          f[k] = _mm256_cvtpd_ps(_mm256_sub_pd(xk, from[k]));
        else
          _mm256_storeu_pd(x + 4 * k, xk);
      }
      if (!kFloat) continue;
      const __m128 wf = _mm256_cvtpd_ps(_mm256_loadu_pd(w + n));
      const __m128i f0 = _mm_castps_si128(f[0]), f1 = _mm_castps_si128(f[1]), f2 = _mm_castps_si128(f[2]);
      _mm_store_ps(&xf[n].x, _mm_blend_ps(f[0], _mm_shuffle_ps(wf, wf, 0x00), 8));
      _mm_store_ps(&xf[n + 1].x, _mm_blend_ps(_mm_castsi128_ps(_mm_alignr_epi8(f1, f0, 12)), _mm_shuffle_ps(wf, wf, 0x55), 8));
      _mm_store_ps(&xf[n + 2].x, _mm_blend_ps(_mm_castsi128_ps(_mm_alignr_epi8(f2, f1, 8)), _mm_shuffle_ps(wf, wf, 0xAA), 8));
      _mm_store_ps(&xf[n + 3].x, _mm_blend_ps(_mm_castsi128_ps(_mm_srli_si128(f2, 4)), wf, 8));
    }
    return n;
  }

  // finish's double velocities on particles [p, p + count), four at a time: the same bits.
  __attribute__((target("avx2"))) static std::size_t velocities_wide(const SubstepContext& c, std::size_t p, std::size_t count, SReal inv_h) {
    double* v = c.v[p].data();
    const double* x = c.x[p].data();
    const double* x_start = c.x_start[p].data();
    const __m256d ih = _mm256_set1_pd(inv_h);
    const std::size_t n = count / 4 * 4;
    for (std::size_t i = 0; i < 3 * n; i += 4) _mm256_storeu_pd(v + i, _mm256_mul_pd(_mm256_sub_pd(_mm256_loadu_pd(x + i), _mm256_loadu_pd(x_start + i)), ih));
    return n;
  }

  // clamp_speed on v[0, count) (count a multiple of four), four particles at a time tested
  // against a bound no speed under vmax reaches (3 × the largest squared coordinate ≥ |v|²):
  // only the four of a test that fails go through clamp_speed, so the bits are its own.
  __attribute__((target("avx2"))) static std::uint32_t clamp_speeds_wide(SVec3* v, std::size_t count, SReal vmax) {
    const __m256d bound = _mm256_set1_pd(SReal(0.99 / 3) * vmax * vmax);
    std::uint32_t clamped = 0;
    for (std::size_t n = 0; n < count; n += 4) {
      const double* c = v[n].data();
      const __m256d a = _mm256_loadu_pd(c), b = _mm256_loadu_pd(c + 4), d = _mm256_loadu_pd(c + 8);
      const __m256d most = _mm256_max_pd(_mm256_max_pd(_mm256_mul_pd(a, a), _mm256_mul_pd(b, b)), _mm256_mul_pd(d, d));
      if (_mm256_movemask_pd(_mm256_cmp_pd(most, bound, _CMP_LE_OQ)) == 0xF) continue;  // (a NaN speed may pass: clamp_speed leaves it)
      for (std::size_t j = n; j < n + 4; ++j) clamped += clamp_speed(v[j], vmax);
    }
    return clamped;
  }

  // finish's float positions and velocities on particles [p, p + count), four at a time, the
  // same operations per coordinate: the same bits. Returns how many it did.
  __attribute__((target("avx2"))) std::size_t finish_wide_f(const SubstepContext& c, std::size_t p, std::size_t count, const SVec3& origin,
                                                             SReal inv_h) {
    double* x = c.x[p].data();
    double* v = c.v[p].data();
    const double* x_start = c.x_start[p].data();
    const FloatPoint* xf = m_xf.data() + p;
    __m256d from[3];
    axis_rows(origin, from);
    const __m256d ih = _mm256_set1_pd(inv_h);
    std::size_t n = 0;
    for (; n + 4 <= count; n += 4, x += 12, v += 12, x_start += 12) {
      const __m128 p0 = _mm_load_ps(&xf[n].x), p1 = _mm_load_ps(&xf[n + 1].x), p2 = _mm_load_ps(&xf[n + 2].x), p3 = _mm_load_ps(&xf[n + 3].x);
      const __m128 f[3] = {_mm_blend_ps(p0, _mm_shuffle_ps(p1, p1, 0x00), 8), _mm_shuffle_ps(p1, p2, _MM_SHUFFLE(1, 0, 2, 1)),
                           _mm_blend_ps(_mm_castsi128_ps(_mm_slli_si128(_mm_castps_si128(p3), 4)), _mm_movehl_ps(p2, p2), 1)};
      for (int k = 0; k < 3; ++k) {
        const __m256d xk = _mm256_add_pd(from[k], _mm256_cvtps_pd(f[k]));
        _mm256_storeu_pd(x + 4 * k, xk);
        _mm256_storeu_pd(v + 4 * k, _mm256_mul_pd(_mm256_sub_pd(xk, _mm256_loadu_pd(x_start + 4 * k)), ih));
      }
    }
    return n;
  }
#endif

  // --- KernelPath::kFloat: the passes on float positions --------------------------------------

  static FloatPoint to_float(const SVec3& x, double w) {
    return {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z()), static_cast<float>(w)};
  }

  // Tethers [0, count) on the float copies, in float: the limits stage's arithmetic, with no
  // velocity to change (the velocity loop after them makes it). Eight at a time with AVX2, the
  // same bits. Only for independent tethers: a batch's particles differ and no anchor is written.
  void project_tethers_f(const Tether* tether, std::size_t count) {
    FloatPoint* x = m_xf.data();
    std::size_t k = 0;
#if defined(CLOTHSIM_AVX2_KERNELS)
    if (m_wide) k = project_tethers_wide_f(tether, count);
#endif
    for (; k < count; ++k) {
      const Tether& t = tether[k];
      FloatPoint& p = x[t.particle];
      const FloatPoint& a = x[t.anchor];
      const float dx = p.x - a.x, dy = p.y - a.y, dz = p.z - a.z;
      const float l2 = (dx * dx + dy * dy) + dz * dz, max_l = static_cast<float>(t.max_length);
      if (l2 <= max_l * max_l) continue;
      const float s = max_l / std::sqrt(l2);
      p.x = a.x + dx * s;
      p.y = a.y + dy * s;
      p.z = a.z + dz * s;
    }
  }

  template <bool kLambda>
  void project_runs_f(std::size_t first, std::size_t last) {
#if defined(CLOTHSIM_AVX2_KERNELS)
    if (m_wide) {
      project_wide_f<kLambda>(first, last);
      return;
    }
#endif
    for (std::size_t r = first; r < last; ++r) {
      const std::size_t end = m_layout.run_begin[r + 1];
      if (m_layout.run_kind[r] == kPinnedRun)
        for (std::size_t i = m_layout.run_begin[r]; i < end; ++i) project_one_f<kLambda, true>(m_xf.data(), i);
      else
        for (std::size_t i = m_layout.run_begin[r]; i < end; ++i) project_one_f<kLambda, false>(m_xf.data(), i);
    }
  }

  // project_one in float, the inverse masses in w. The wide kernel does the same operations lane
  // by lane, in the same order and without fused multiply-add: the same bits.
  template <bool kLambda, bool kPinned>
  void project_one_f(FloatPoint* x, std::size_t i) {
    const DistanceConstraint& ci = m_layout.constraints[i];
    FloatPoint& a = x[ci.a];
    FloatPoint& b = x[ci.b];
    const float dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
    const float l2 = (dx * dx + dy * dy) + dz * dz;
    if (!(l2 > 1e-24f)) return;
    const float l = std::sqrt(l2);
    float dl = m_rest_f[i] - l;
    if (kLambda) dl -= m_alpha_f[i] * m_lambda_f[i];
    dl *= m_inv_denominator_f[i];
    if (kLambda) m_lambda_f[i] += dl;
    const float s = dl / l;
    const float cx = dx * s, cy = dy * s, cz = dz * s;
    if (!kPinned || a.w != 0) {
      a.x -= a.w * cx;
      a.y -= a.w * cy;
      a.z -= a.w * cz;
    }
    if (!kPinned || b.w != 0) {
      b.x += b.w * cx;
      b.y += b.w * cy;
      b.z += b.w * cz;
    }
  }

#if defined(CLOTHSIM_AVX2_KERNELS)
  // Tethers eight at a time (project_tethers_f lane by lane); returns where it stopped.
  __attribute__((target("avx2"))) std::size_t project_tethers_wide_f(const Tether* t, std::size_t count) {
    FloatPoint* x = m_xf.data();
    std::size_t k = 0;
    for (; k + 8 <= count; k += 8, t += 8) {
      FloatPoint* pp[8];
      FloatPoint* pa[8];
      alignas(32) float max_length[8];
      for (int j = 0; j < 8; ++j) {
        pp[j] = x + t[j].particle;
        pa[j] = x + t[j].anchor;
        max_length[j] = static_cast<float>(t[j].max_length);
      }
      __m256 xp, yp, zp, wp, xa, ya, za, wa;
      load_lanes_f(pp, xp, yp, zp, wp);
      load_lanes_f(pa, xa, ya, za, wa);
      const __m256 dx = _mm256_sub_ps(xp, xa), dy = _mm256_sub_ps(yp, ya), dz = _mm256_sub_ps(zp, za);
      const __m256 l2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz));
      const __m256 max_l = _mm256_load_ps(max_length);
      const __m256 stretched = _mm256_cmp_ps(l2, _mm256_mul_ps(max_l, max_l), _CMP_NLE_UQ);  // not l2 <= max²
      if (_mm256_movemask_ps(stretched) == 0) continue;
      const __m256 s = _mm256_div_ps(max_l, _mm256_sqrt_ps(l2));
      store_lanes_f(pp, _mm256_blendv_ps(xp, _mm256_add_ps(xa, _mm256_mul_ps(dx, s)), stretched),
                    _mm256_blendv_ps(yp, _mm256_add_ps(ya, _mm256_mul_ps(dy, s)), stretched),
                    _mm256_blendv_ps(zp, _mm256_add_ps(za, _mm256_mul_ps(dz, s)), stretched), wp);
    }
    return k;
  }

  // Eight constraints of an independent run at a time, the rest one by one.
  template <bool kLambda>
  __attribute__((target("avx2"))) void project_wide_f(std::size_t first, std::size_t last) {
    FloatPoint* x = m_xf.data();
    const DistanceConstraint* k = m_layout.constraints.data();
    const std::uint32_t* runs = m_layout.run_begin.data();
    const std::uint8_t* kind = m_layout.run_kind.data();
    const float* rest = m_rest_f.get();
    const float* alpha = m_alpha_f.get();
    const float* inv_denominator = m_inv_denominator_f.get();
    float* lambda = m_lambda_f.get();
    for (std::size_t r = first; r < last; ++r) {
      std::size_t i = runs[r];
      const std::size_t end = runs[r + 1];
      const std::uint8_t run_kind = kind[r];
      for (; run_kind == kIndependentRun && i + 8 <= end; i += 8) {
        FloatPoint* pa[8];
        FloatPoint* pb[8];
        for (int j = 0; j < 8; ++j) {
          pa[j] = x + k[i + j].a;
          pb[j] = x + k[i + j].b;
        }
        __m256 xa, ya, za, wa, xb, yb, zb, wb;
        load_lanes_f(pa, xa, ya, za, wa);
        load_lanes_f(pb, xb, yb, zb, wb);
        const __m256 dx = _mm256_sub_ps(xb, xa), dy = _mm256_sub_ps(yb, ya), dz = _mm256_sub_ps(zb, za);
        const __m256 l2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz));
        if (_mm256_movemask_ps(_mm256_cmp_ps(l2, _mm256_set1_ps(1e-24f), _CMP_GT_OQ)) != 0xFF) {
          for (std::size_t j = i; j < i + 8; ++j) project_one_f<kLambda, false>(x, j);  // a degenerate one
          continue;
        }
        const __m256 l = _mm256_sqrt_ps(l2);
        __m256 dl = _mm256_sub_ps(_mm256_loadu_ps(rest + i), l);
        if (kLambda) dl = _mm256_sub_ps(dl, _mm256_mul_ps(_mm256_loadu_ps(alpha + i), _mm256_loadu_ps(lambda + i)));
        dl = _mm256_mul_ps(dl, _mm256_loadu_ps(inv_denominator + i));
        if (kLambda) _mm256_storeu_ps(lambda + i, _mm256_add_ps(_mm256_loadu_ps(lambda + i), dl));
        const __m256 s = _mm256_div_ps(dl, l);
        const __m256 cx = _mm256_mul_ps(dx, s), cy = _mm256_mul_ps(dy, s), cz = _mm256_mul_ps(dz, s);
        store_lanes_f(pa, _mm256_sub_ps(xa, _mm256_mul_ps(wa, cx)), _mm256_sub_ps(ya, _mm256_mul_ps(wa, cy)),
                      _mm256_sub_ps(za, _mm256_mul_ps(wa, cz)), wa);
        store_lanes_f(pb, _mm256_add_ps(xb, _mm256_mul_ps(wb, cx)), _mm256_add_ps(yb, _mm256_mul_ps(wb, cy)),
                      _mm256_add_ps(zb, _mm256_mul_ps(wb, cz)), wb);
      }
      // Four of a run's last seven at once (runs are short on a small garment: a seventh of the
      // character's constraints are in tails of eight), the rest one by one.
      if (run_kind == kIndependentRun && i + 4 <= end) {
        if (!project_four_f<kLambda>(x, i)) {
          for (std::size_t j = i; j < i + 4; ++j) project_one_f<kLambda, false>(x, j);
        }
        i += 4;
      }
      if (run_kind == kPinnedRun)
        for (; i < end; ++i) project_one_f<kLambda, true>(x, i);
      else
        for (; i < end; ++i) project_one_f<kLambda, false>(x, i);
    }
  }

  // Constraints i..i+3 as four SSE lanes, the same operations as project_one_f; false (nothing
  // written) when one of them is degenerate.
  template <bool kLambda>
  __attribute__((target("avx2"))) bool project_four_f(FloatPoint* x, std::size_t i) {
    const DistanceConstraint* k = m_layout.constraints.data() + i;
    float* pa[4] = {&x[k[0].a].x, &x[k[1].a].x, &x[k[2].a].x, &x[k[3].a].x};
    float* pb[4] = {&x[k[0].b].x, &x[k[1].b].x, &x[k[2].b].x, &x[k[3].b].x};
    __m128 xa = _mm_load_ps(pa[0]), ya = _mm_load_ps(pa[1]), za = _mm_load_ps(pa[2]), wa = _mm_load_ps(pa[3]);
    __m128 xb = _mm_load_ps(pb[0]), yb = _mm_load_ps(pb[1]), zb = _mm_load_ps(pb[2]), wb = _mm_load_ps(pb[3]);
    _MM_TRANSPOSE4_PS(xa, ya, za, wa);
    _MM_TRANSPOSE4_PS(xb, yb, zb, wb);
    const __m128 dx = _mm_sub_ps(xb, xa), dy = _mm_sub_ps(yb, ya), dz = _mm_sub_ps(zb, za);
    const __m128 l2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    if (_mm_movemask_ps(_mm_cmpgt_ps(l2, _mm_set1_ps(1e-24f))) != 0xF) return false;
    const __m128 l = _mm_sqrt_ps(l2);
    __m128 dl = _mm_sub_ps(_mm_loadu_ps(m_rest_f.get() + i), l);
    if (kLambda) dl = _mm_sub_ps(dl, _mm_mul_ps(_mm_loadu_ps(m_alpha_f.get() + i), _mm_loadu_ps(m_lambda_f.get() + i)));
    dl = _mm_mul_ps(dl, _mm_loadu_ps(m_inv_denominator_f.get() + i));
    if (kLambda) _mm_storeu_ps(m_lambda_f.get() + i, _mm_add_ps(_mm_loadu_ps(m_lambda_f.get() + i), dl));
    const __m128 s = _mm_div_ps(dl, l);
    const __m128 cx = _mm_mul_ps(dx, s), cy = _mm_mul_ps(dy, s), cz = _mm_mul_ps(dz, s);
    xa = _mm_sub_ps(xa, _mm_mul_ps(wa, cx));
    ya = _mm_sub_ps(ya, _mm_mul_ps(wa, cy));
    za = _mm_sub_ps(za, _mm_mul_ps(wa, cz));
    xb = _mm_add_ps(xb, _mm_mul_ps(wb, cx));
    yb = _mm_add_ps(yb, _mm_mul_ps(wb, cy));
    zb = _mm_add_ps(zb, _mm_mul_ps(wb, cz));
    _MM_TRANSPOSE4_PS(xa, ya, za, wa);
    _MM_TRANSPOSE4_PS(xb, yb, zb, wb);
    _mm_store_ps(pa[0], xa), _mm_store_ps(pa[1], ya), _mm_store_ps(pa[2], za), _mm_store_ps(pa[3], wa);
    _mm_store_ps(pb[0], xb), _mm_store_ps(pb[1], yb), _mm_store_ps(pb[2], zb), _mm_store_ps(pb[3], wb);
    return true;
  }
#endif

  void project_bending(const SpringNetwork& net, SVec3* x, SReal h, Real scale) {
    const SReal inv_h2 = 1 / (h * h);
    SReal* lambda = m_lambda.get() + m_layout.constraints.size();
    const SReal* w = m_inv_mass.data();
    for (const DihedralBend& b : net.dihedral) {
      SReal& lam = *lambda++;
      const DihedralGradient g = dihedral_gradient(x[b.a], x[b.b], x[b.c], x[b.d]);
      if (!g.valid) continue;
      const SReal cval = wrap_angle(g.angle - b.rest_angle);
      const SReal denom = w[b.a] * g.g[0].squaredNorm() + w[b.b] * g.g[1].squaredNorm() + w[b.c] * g.g[2].squaredNorm() +
                          w[b.d] * g.g[3].squaredNorm();
      const SReal alpha = inv_h2 / (SReal(b.stiffness) * scale);
      if (!(denom + alpha > 0)) continue;
      const SReal dl = (-cval - alpha * lam) / (denom + alpha);
      lam += dl;
      x[b.a] += (w[b.a] * dl) * g.g[0];
      x[b.b] += (w[b.b] * dl) * g.g[1];
      x[b.c] += (w[b.c] * dl) * g.g[2];
      x[b.d] += (w[b.d] * dl) * g.g[3];
    }
  }

  const XpbdLayout& m_layout;  // the asset's, shared
  const std::vector<double>& m_inv_mass = m_layout.inv_mass;
  bool m_wide = false;                // the AVX2 pass runs on this CPU
  KernelPath m_kernels = KernelPath::kAuto;
  std::unique_ptr<SReal[]> m_alpha, m_inv_denominator;
  std::size_t m_multipliers = 0;  // constraints + hinges
  std::unique_ptr<SReal[]> m_lambda;  // null until configure() needs it
  std::vector<std::uint32_t> m_clamped;  // per part, the speeds its last loop clamped
  SReal m_prepared_h = -1;
  Real m_prepared_scale = -1;
  // KernelPath::kFloat (empty until configure() asks for it): positions, and per constraint its
  // rest length, α̃, 1 / (w_a + w_b + α̃) and λ, in float.
  std::vector<FloatPoint> m_xf;
  std::unique_ptr<float[]> m_rest_f, m_alpha_f, m_inv_denominator_f, m_lambda_f;
};

}  // namespace

std::unique_ptr<Solver> make_xpbd_solver(Integrator, const SpringNetwork& net, const SimulationAsset& cooked) {
  return std::make_unique<XpbdSolver>(net, cooked.xpbd(net));
}

}  // namespace clothsim::detail

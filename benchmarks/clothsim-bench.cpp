// SPDX-License-Identifier: MIT
//
// clothsim-bench: the scene runner of docs/interfaces.md. Every scene × integrator ×
// a few substep / iteration counts, and Bullet's btSoftBody on the same scenes in the same run.
// Time only the step over frames [warmup, frames); median (and min) over repeats; quality from
// the first repeat; error against a converged reference run (XPBD, 64 substeps).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "bullet_scenes.h"
#include "clothsim/clothsim.h"
#include "job_systems.h"
#include "scenes.h"

namespace {

using namespace clothsim;
using Clock = std::chrono::steady_clock;

constexpr int kExitOk = 0, kExitBadInput = 2, kExitHashMismatch = 4;

struct Config {
  Integrator integrator;
  int substeps, iterations;
};

struct Row {
  std::string engine, scene, integrator;
  int substeps = 1, iterations = 1;
  std::size_t particles = 0, springs = 0;
  int threads = 1;
  double us_min = 0, us_median = 0;
  double max_strain = 0, peak_strain = 0, mean_strain = 0, max_penetration_mm = 0, rms_velocity = 0;
  std::optional<double> rms_error_m;
  std::uint64_t hash = 0;
  std::size_t garments = 1;
  std::optional<std::size_t> self_intersections;  // worst frame after the first 10, where measured
  bool blew_up = false;
};

// A row "blew up" when the cloth was reset, any position went non-finite, or any structural edge
// is more than doubled at the last frame (max_strain > 1): a cloth torn that far is not a result,
// whatever its other columns say. Such rows print nan in their metric columns.
constexpr double kBlownUpStrain = 1.0;

struct Options {
  int frames = 600, warmup = 60, repeats = 3, reference_substeps = 64, snapshot_every = 10;
};

using Snapshots = std::vector<std::vector<Vec3>>;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

bool is_explicit(Integrator i) {
  return i == Integrator::kExplicitEuler || i == Integrator::kSymplecticEuler || i == Integrator::kVerlet;
}

// Substep / iteration counts to measure for one integrator on one scene.
std::vector<Config> configs_for(Integrator integrator, const GarmentAsset& asset, Real dt) {
  switch (integrator) {
    case Integrator::kXpbd:
      return {{integrator, 1, 1}, {integrator, 2, 1}, {integrator, 4, 1}, {integrator, 8, 1}, {integrator, 2, 4}};
    case Integrator::kImplicitEuler:
      return {{integrator, 1, 10}, {integrator, 1, 30}, {integrator, 2, 10}};
    case Integrator::kFastMassSpring:
      return {{integrator, 1, 5}, {integrator, 1, 10}, {integrator, 2, 5}};
    default: {
      // At the stable step (capped), and at a quarter of it (flagged unstable).
      const Real stable = explicit_stable_step(asset.network);
      const int needed = std::isfinite(stable) ? static_cast<int>(std::ceil(dt / (Real(0.9) * stable))) : 1;
      const int stable_substeps = std::clamp(needed, 1, 400);
      return {{integrator, stable_substeps, 1}, {integrator, std::max(1, stable_substeps / 4), 1}};
    }
  }
}

// --substeps / --iterations: the given counts (their product) instead of the integrator's own list.
// Without --iterations, the scene's own count for that integrator.
std::vector<Config> chosen_configs(Integrator integrator, const scenes::Scene& scene, const std::vector<int>& substeps,
                                   const std::vector<int>& iterations) {
  const GarmentAsset& asset = *scene.asset;
  const Real dt = 1 / scene.fps;
  if (substeps.empty() && iterations.empty()) return configs_for(integrator, asset, dt);
  std::vector<int> subs = substeps, its = iterations;
  if (subs.empty())
    for (const Config& c : configs_for(integrator, asset, dt)) subs.push_back(c.substeps);
  if (its.empty()) {
    GarmentSettings own = scene.settings;
    own.integrator = integrator;
    its = {clothsim::iterations(own)};
  }
  std::sort(subs.begin(), subs.end());
  subs.erase(std::unique(subs.begin(), subs.end()), subs.end());
  std::vector<Config> out;
  for (int s : subs)
    for (int i : its) out.push_back({integrator, s, i});
  return out;
}

// --set KEY=VALUE: one setting of the scene changed for every row (and the reference), to
// measure what it does. Returns an error message, or "" when applied.
std::string apply_setting(const std::string& kv, scenes::Scene& scene) {
  const std::size_t eq = kv.find('=');
  if (eq == std::string::npos) return "--set expects KEY=VALUE, got '" + kv + "'";
  const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) return "--set " + key + ": '" + text + "' is not a number";
  GarmentSettings& s = scene.settings;
  CollisionSettings& c = s.collision;
  if (key == "static_friction") c.static_friction = Real(v);
  else if (key == "kinetic_friction") c.kinetic_friction = Real(v);
  else if (key == "friction") c.static_friction = c.kinetic_friction = Real(v);
  else if (key == "thickness") c.thickness = Real(v);
  else if (key == "continuous") c.continuous = v != 0;
  else if (key == "edges") c.edges = v != 0;
  else if (key == "collision") c.enabled = v != 0;
  else if (key == "float_kernels") s.kernels = v != 0 ? KernelPath::kFloat : KernelPath::kAuto;
  else if (key == "linear_damping") s.linear_damping = Real(v);
  else if (key == "max_speed") s.max_speed = v > 0 ? Real(v) : std::numeric_limits<Real>::infinity();
  else if (key == "overstretch_limit") s.overstretch_limit = Real(v);
  else if (key == "ease_in") s.ease_in = Real(v);
  else if (key == "self_collision") s.self_collision.enabled = v != 0;
  else if (key == "self_thickness") s.self_collision.thickness = Real(v);
  else if (key == "self_interval") s.self_collision.substep_interval = static_cast<int>(v);
  else if (key == "self_clear_interval") s.self_collision.clear_interval = static_cast<int>(v);
  else if (key == "self_edges") s.self_collision.edges = v != 0;
  else if (key == "tethers") {
    if (v != 0) return "--set tethers: only 0 (remove the asset's tethers) is supported";
    auto edited = std::make_shared<GarmentAsset>(*scene.asset);
    edited->network.tethers.clear();
    if (Status st = cook_asset(*edited); !st) return "--set tethers=0: " + st.message();
    scene.asset = edited;
  } else {
    return "--set: unknown key '" + key + "' (static_friction, kinetic_friction, friction, thickness, continuous, edges, collision, float_kernels, "
           "linear_damping, max_speed, overstretch_limit, ease_in, self_collision, self_thickness, self_interval, self_clear_interval, self_edges, tethers)";
  }
  return "";
}

double rms_error(const Snapshots& run, const Snapshots& reference) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t s = 0; s < std::min(run.size(), reference.size()); ++s)
    for (std::size_t v = 0; v < run[s].size(); ++v) {
      sum += double((run[s][v] - reference[s][v]).squaredNorm());
      ++n;
    }
  return n > 0 ? std::sqrt(sum / double(n)) : 0;
}

// One clothsim run: per-frame step times (over the measured frames) and, optionally, metrics.
struct RunOutput {
  double us_per_frame = 0;
  Snapshots snapshots;
  Row metrics;
};

// Rows whose self-intersections are counted (a cost, outside the timed step): those with
// self-collision on, and every s4-pile row, whose point is the count with it on and off.
bool counts_self_intersections(const scenes::Scene& scene, const GarmentSettings& settings) {
  return settings.self_collision.enabled || scene.name == "s4-pile";
}

// One measured frame of a garment into a row: reset or non-finite → blew up; the worst strain;
// the deepest penetration and the most self-intersections after the first 10 frames.
void watch_frame(const GarmentAsset& asset, const Garment& g, const StepResult& r, int frame, bool count_self, Row& row) {
  if (r.has(kWarnUnstableReset)) row.blew_up = true;
  const StrainStats strain = structural_strain(asset, g.positions());
  if (!std::isfinite(strain.max)) row.blew_up = true;
  row.peak_strain = std::max(row.peak_strain, double(strain.max));
  if (frame < 10) return;
  row.max_penetration_mm = std::max(row.max_penetration_mm, 1000.0 * double(max_penetration(g)));
  if (count_self) row.self_intersections = std::max(row.self_intersections.value_or(0), self_intersections(g));
}

// One garment's run; with `jobs`, its stages shared over them (Garment::step with a JobSystem).
RunOutput run_clothsim(const scenes::Scene& scene, const GarmentSettings& settings, const Options& o, bool measure,
                       JobSystem* jobs = nullptr) {
  RunOutput out;
  Result<Garment> created = Garment::create(scene.asset, settings);
  if (!created) {
    out.metrics.blew_up = true;
    return out;
  }
  Garment& g = created.value();
  Pose pose;
  const Real dt = 1 / scene.fps;
  double total_us = 0;
  for (int f = 0; f < o.frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    const auto t0 = Clock::now();
    const StepResult r = jobs ? g.step(pose, dt, *jobs) : g.step(pose, dt);
    const auto t1 = Clock::now();
    if (f >= o.warmup) total_us += std::chrono::duration<double, std::micro>(t1 - t0).count();
    if (!measure) continue;
    watch_frame(*scene.asset, g, r, f, counts_self_intersections(scene, settings), out.metrics);
    if ((f + 1) % o.snapshot_every == 0) out.snapshots.emplace_back(g.positions().begin(), g.positions().end());
  }
  out.us_per_frame = total_us / double(std::max(1, o.frames - o.warmup));
  if (measure) {
    const StrainStats last = structural_strain(*scene.asset, g.positions());
    out.metrics.max_strain = last.max;
    out.metrics.mean_strain = last.mean;
    if (!(last.max <= kBlownUpStrain)) out.metrics.blew_up = true;
    out.metrics.rms_velocity = rms_velocity(g);
    out.metrics.hash = hash_positions(g.positions());
    for (const Vec3& p : g.positions())
      if (!p.allFinite()) out.metrics.blew_up = true;
  }
  return out;
}

double trivial_parallel_seconds(JobSystem& pool, int tasks);

// One row per entry of `jobs` (null: the calling thread only), the runs alternating per repeat
// so that every row sees the machine in the same state. With a second entry, `trivial_speedup`
// is what a trivially parallel loop got from its threads, measured after each repeat.
std::vector<Row> measure_clothsim(const scenes::Scene& scene, const Config& c, const Options& o, const Snapshots* reference,
                                  const std::vector<JobSystem*>& jobs, double* trivial_speedup = nullptr) {
  GarmentSettings s = scene.settings;
  s.integrator = c.integrator;
  s.substeps = c.substeps;
  set_iterations(s, c.iterations);
  std::vector<std::vector<double>> times(jobs.size());
  std::vector<Row> rows(jobs.size());
  SerialJobSystem serial;
  std::vector<double> trivial_1, trivial_n;
  for (int r = 0; r < o.repeats; ++r) {
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      RunOutput out = run_clothsim(scene, s, o, r == 0, jobs[j]);
      times[j].push_back(out.us_per_frame);
      if (r > 0) continue;
      rows[j] = out.metrics;
      if (reference != nullptr) rows[j].rms_error_m = rms_error(out.snapshots, *reference);
    }
    if (trivial_speedup != nullptr && jobs.size() > 1 && jobs[1] != nullptr) {
      const int tasks = 4 * static_cast<int>(jobs[1]->thread_count());
      trivial_1.push_back(trivial_parallel_seconds(serial, tasks));
      trivial_n.push_back(trivial_parallel_seconds(*jobs[1], tasks));
    }
  }
  if (!trivial_1.empty()) *trivial_speedup = median(trivial_1) / median(trivial_n);
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    Row& row = rows[j];
    row.engine = "clothsim";
    row.scene = scene.name;
    row.integrator = to_string(c.integrator);
    row.substeps = c.substeps;
    row.iterations = is_explicit(c.integrator) ? 1 : c.iterations;
    row.particles = scene.asset->network.particle_count();
    row.springs = scene.asset->network.spring_count();
    row.threads = jobs[j] ? jobs[j]->thread_count() : 1;
    row.us_min = *std::min_element(times[j].begin(), times[j].end());
    row.us_median = median(times[j]);
  }
  return rows;
}

Row measure_bullet(const scenes::Scene& scene, int passes, const Options& o) {
  Row row;
  row.engine = "bullet";
  row.scene = scene.name;
  row.integrator = "bullet-pbd";
  row.iterations = passes;
  row.particles = scene.asset->vertex_count();
  std::vector<double> times;
  std::vector<Vec3> x;
  for (int r = 0; r < o.repeats; ++r) {
    std::unique_ptr<bench::BulletScene> b =
        bench::make_bullet_scene(scene.name, passes, scene.asset->mesh.positions, scene.asset->mesh.triangles);
    const double dt = 1.0 / double(scene.fps);
    double total_us = 0;
    for (int f = 0; f < o.frames; ++f) {
      const auto t0 = Clock::now();
      b->step(double(f + 1) * dt, dt);
      const auto t1 = Clock::now();
      if (f >= o.warmup) total_us += std::chrono::duration<double, std::micro>(t1 - t0).count();
      if (r > 0) continue;
      b->positions(x);
      const StrainStats strain = structural_strain(*scene.asset, x);
      row.peak_strain = std::max(row.peak_strain, double(strain.max));
      if (!std::isfinite(strain.max)) row.blew_up = true;
      if (f >= 10) row.max_penetration_mm = std::max(row.max_penetration_mm, 1000.0 * double(b->penetration()));
      if (f + 1 == o.frames) {
        const StrainStats last = structural_strain(*scene.asset, x);
        row.max_strain = last.max;
        row.mean_strain = last.mean;
        if (!(last.max <= kBlownUpStrain)) row.blew_up = true;
        row.hash = hash_positions(x);
      }
    }
    times.push_back(total_us / double(std::max(1, o.frames - o.warmup)));
  }
  // Bullet's springs: its links (edges incl. diagonals) and distance-2 bending links.
  row.springs = 0;
  row.us_min = *std::min_element(times.begin(), times.end());
  row.us_median = median(times);
  return row;
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void print_header() {
  std::printf(
      "engine,scene,integrator,substeps,iterations,particles,springs,threads,us_per_frame_min,us_per_frame_median,max_strain,"
      "peak_strain,mean_strain,max_penetration_mm,rms_velocity,rms_error_m,hash,garments,self_intersections\n");
}

void print_row(const Row& r) {
  const auto metric = [&](double v, int precision) -> std::string {
    if (r.blew_up || !std::isfinite(v)) return "nan";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    return buf;
  };
  const std::string self = r.self_intersections ? std::to_string(*r.self_intersections) : "";
  std::printf("%s,%s,%s,%d,%d,%zu,%zu,%d,%.2f,%.2f,%s,%s,%s,%s,%s,%s,%s,%zu,%s\n", r.engine.c_str(), r.scene.c_str(), r.integrator.c_str(),
              r.substeps, r.iterations, r.particles, r.springs, r.threads, r.us_min, r.us_median, metric(r.max_strain, 6).c_str(),
              metric(r.peak_strain, 6).c_str(), metric(r.mean_strain, 6).c_str(), metric(r.max_penetration_mm, 5).c_str(),
              metric(r.rms_velocity, 5).c_str(), r.rms_error_m ? metric(*r.rms_error_m, 5).c_str() : "", hex(r.hash).c_str(), r.garments,
              self.c_str());
  std::fflush(stdout);
}

// S1 flags from 1k to 64k particles: time per frame and the fitted exponent of time on particles.
int run_scaling(const Options& o) {
  std::printf("particles,us_per_frame_median\n");
  std::vector<double> lx, ly;
  for (int n : {32, 45, 64, 90, 128, 181, 256}) {
    const TriangleMesh mesh = scenes::make_grid(n, n, Vec3(-0.5f, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
    std::vector<Pin> pins;
    for (int c = 0; c < n; ++c) pins.push_back(Pin{static_cast<std::uint32_t>(c), kWorldJoint});
    BuildSettings b;
    b.springs.total_mass = 1;
    scenes::Scene scene;
    scene.name = "s1-flag-" + std::to_string(n);
    scene.asset = build_cloth(mesh, pins, b).value();
    scene.settings.integrator = Integrator::kXpbd;
    scene.settings.substeps = 2;
    scene.settings.xpbd.passes = 1;
    scene.pose_at = [](double, Pose& p) { p.joints.clear(); };
    std::vector<double> times;
    for (int r = 0; r < o.repeats; ++r) times.push_back(run_clothsim(scene, scene.settings, o, false).us_per_frame);
    const double t = median(times);
    std::printf("%d,%.1f\n", n * n, t);
    std::fflush(stdout);
    lx.push_back(std::log(double(n * n)));
    ly.push_back(std::log(t));
  }
  // Least-squares slope of log time on log particles.
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    mx += lx[i] / double(lx.size());
    my += ly[i] / double(ly.size());
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    sxy += (lx[i] - mx) * (ly[i] - my);
    sxx += (lx[i] - mx) * (lx[i] - mx);
  }
  std::fprintf(stderr, "clothsim-bench: time ~ particles^%.3f (xpbd, 2 substeps, 1 iteration)\n", sxy / sxx);
  return kExitOk;
}


// --- crowds ---------------------------------------------------------------------------------

std::uint64_t mix(std::uint64_t combined, std::uint64_t hash) {
  for (int b = 0; b < 8; ++b) {
    combined ^= (hash >> (8 * b)) & 0xffu;
    combined *= 1099511628211ull;
  }
  return combined;
}

// K characters of the character scene sharing one asset, character k at phase k/K of the walk
// cycle, stepped together by a CrowdStepper on `jobs`. Time per frame is the whole crowd's.
RunOutput run_crowd(const scenes::Scene& scene, int crowd, JobSystem& jobs, const Options& o, bool measure) {
  RunOutput out;
  std::vector<Garment> garments;
  for (int k = 0; k < crowd; ++k) garments.push_back(Garment::create(scene.asset, scene.settings).value());
  const double cycle = scene.body && !scene.body->clips.empty() ? double(scene.body->clips[0].duration) : 1.0;
  std::vector<Pose> poses(garments.size());
  std::vector<CrowdMember> members(garments.size());
  CrowdStepper stepper;
  const Real dt = 1 / scene.fps;
  double total_us = 0;
  for (int f = 0; f < o.frames; ++f) {
    for (std::size_t k = 0; k < garments.size(); ++k) {
      scene.pose_at(double(f + 1) / scene.fps + cycle * double(k) / double(crowd), poses[k]);
      members[k] = CrowdMember{&garments[k], &poses[k], dt, {}};
    }
    const auto t0 = Clock::now();
    const Status status = stepper.step(members, jobs);
    const auto t1 = Clock::now();
    if (f >= o.warmup) total_us += std::chrono::duration<double, std::micro>(t1 - t0).count();
    if (!status) out.metrics.blew_up = true;
    if (!measure) continue;
    for (std::size_t k = 0; k < garments.size(); ++k)
      watch_frame(*scene.asset, garments[k], members[k].result, f, counts_self_intersections(scene, scene.settings), out.metrics);
  }
  out.us_per_frame = total_us / double(std::max(1, o.frames - o.warmup));
  if (measure) {
    std::uint64_t combined = 1469598103934665603ull;
    double velocity_sq = 0;
    for (const Garment& g : garments) {
      const StrainStats last = structural_strain(*scene.asset, g.positions());
      out.metrics.max_strain = std::max(out.metrics.max_strain, double(last.max));
      out.metrics.mean_strain += double(last.mean) / double(crowd);
      velocity_sq += double(rms_velocity(g)) * double(rms_velocity(g)) / double(crowd);
      combined = mix(combined, hash_positions(g.positions()));
    }
    if (!(out.metrics.max_strain <= kBlownUpStrain)) out.metrics.blew_up = true;
    out.metrics.rms_velocity = std::sqrt(velocity_sq);
    out.metrics.hash = combined;
  }
  return out;
}

// What N threads can give anyone on this machine in the same minutes: independent arithmetic
// tasks (no memory traffic) on `pool`; returns the seconds they took.
double trivial_parallel_seconds(JobSystem& pool, int tasks) {
  std::vector<double> out(static_cast<std::size_t>(tasks));
  const TaskFunction spin = [](void* context, std::size_t i) {
    double x = 1.0 + 1e-9 * double(i), y = 0;
    for (int k = 0; k < 2000000; ++k) y += x = x * 1.0000001 + 1e-12;
    static_cast<double*>(context)[i] = y;
  };
  const auto a = Clock::now();
  pool.parallel_for(out.size(), spin, out.data());
  return std::chrono::duration<double>(Clock::now() - a).count();
}

// The crowd rows: 1 thread and N threads alternating per repeat (side by side in one run).

int run_crowds(int crowd, int threads, const std::string& job_system, const Options& o) {
  Result<scenes::Scene> made = scenes::make_scene("character");
  if (!made) return std::fprintf(stderr, "clothsim-bench: %s\n", made.message().c_str()), kExitBadInput;
  const scenes::Scene& scene = made.value();
  std::vector<int> counts{1};
  if (threads > 1) counts.push_back(threads);
  std::vector<std::unique_ptr<JobSystem>> pools;
  for (int n : counts) pools.push_back(scenes::make_job_system(job_system, n));
  // Per repeat: the crowd on each thread count, then the trivial loop on each, so that both
  // see the machine in the same state (its speed changes by the minute).
  std::vector<std::vector<double>> times(counts.size()), trivial(counts.size());
  std::vector<Row> rows(counts.size());
  for (int r = 0; r < o.repeats; ++r) {
    for (std::size_t i = 0; i < counts.size(); ++i) {
      RunOutput out = run_crowd(scene, crowd, *pools[i], o, r == 0);
      times[i].push_back(out.us_per_frame);
      if (r == 0) rows[i] = out.metrics;
    }
    if (threads > 1)
      for (std::size_t i = 0; i < counts.size(); ++i) trivial[i].push_back(trivial_parallel_seconds(*pools[i], 4 * threads));
  }
  print_header();
  for (std::size_t i = 0; i < counts.size(); ++i) {
    Row& row = rows[i];
    row.engine = "clothsim";
    row.scene = scene.name;
    row.integrator = to_string(scene.settings.integrator);
    row.substeps = scene.settings.substeps;
    row.iterations = iterations(scene.settings);
    row.particles = scene.asset->network.particle_count() * static_cast<std::size_t>(crowd);
    row.springs = scene.asset->network.spring_count() * static_cast<std::size_t>(crowd);
    row.threads = counts[i];
    row.garments = static_cast<std::size_t>(crowd);
    row.us_min = *std::min_element(times[i].begin(), times[i].end());
    row.us_median = median(times[i]);
    print_row(row);
  }
  if (threads > 1) {
    const double crowd_speedup = rows[0].us_median / rows[1].us_median;
    const double trivial_speedup = median(trivial[0]) / median(trivial[1]);
    std::fprintf(stderr,
                 "clothsim-bench: %d characters, %d threads (%s): %.2fx the throughput of 1 thread; a trivially parallel loop: %.2fx "
                 "(the crowd reaches %.0f %% of it)%s\n",
                 crowd, threads, job_system.c_str(), crowd_speedup, trivial_speedup, 100 * crowd_speedup / trivial_speedup,
                 rows[0].hash == rows[1].hash ? "; the same hash on every thread count" : "; HASHES DIFFER");
    if (rows[0].hash != rows[1].hash) return kExitHashMismatch;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"clothsim-bench: scenes x integrators x settings, clothsim and Bullet side by side (CSV on stdout)"};
  std::string scene_arg = "all", engine_arg = "all", integrator_arg = "all", validate;
  Options o;
  bool scaling = false;
  int crowd = 0, threads = 1, solver_parts = 1;
  std::string job_system = "auto";
  std::vector<int> substeps, iterations;
  std::vector<std::string> overrides;
  app.add_option("--scene", scene_arg, "scene name or all")->capture_default_str();
  app.add_option("--engine", engine_arg, "clothsim, bullet or all")->capture_default_str();
  app.add_option("--frames", o.frames, "frames per run")->check(CLI::Range(2, 1000000))->capture_default_str();
  app.add_option("--warmup", o.warmup, "first frames not timed")->check(CLI::Range(0, 1000000))->capture_default_str();
  app.add_option("--repeats", o.repeats, "runs per row (median and min)")->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--integrator", integrator_arg, "integrator name or all")->capture_default_str();
  app.add_option("--reference-substeps", o.reference_substeps, "XPBD substeps of the converged reference")->check(CLI::Range(1, 4096));
  app.add_option("--validate-hash", validate, "expected hash (16 hex digits) of the clothsim rows; exit 4 on mismatch");
  app.add_option("--substeps", substeps, "substep counts to run instead of each integrator's own list (comma-separated)")
      ->delimiter(',')
      ->check(CLI::Range(1, 4096));
  app.add_option("--iterations", iterations, "iteration counts to run with --substeps (comma-separated)")
      ->delimiter(',')
      ->check(CLI::Range(1, 10000));
  app.add_option("--set", overrides, "KEY=VALUE: change one scene setting for every row (repeatable; the keys are listed in docs/interfaces.md)");
  app.add_option("--crowd", crowd, "K characters of the character scene at their own phases, stepped together (rows for 1 and --threads threads)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--job-system", job_system, "with --threads: pool (the library's ThreadPool), tbb (TbbJobSystem), or auto (tbb when built with it)")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads in all, the caller included: rows for 1 and N threads (one garment's stages, or the --crowd)")->check(CLI::Range(1, 256));
  app.add_option("--solver-parts", solver_parts, "build the scenes with XPBD's pass in this many parts (SpringNetworkSettings::solver_parts)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_flag("--scaling", scaling, "time S1 flags from 1k to 64k particles and fit the exponent (own CSV)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "clothsim-bench: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }
  if (o.warmup >= o.frames) {
    std::cerr << "clothsim-bench: --warmup must be below --frames\n";
    return kExitBadInput;
  }
  if (scaling) return run_scaling(o);
  if (const std::string why = scenes::resolve_job_system(job_system); !why.empty()) {
    std::cerr << "clothsim-bench: " << why << "\n";
    return kExitBadInput;
  }
  if (crowd > 0) return run_crowds(crowd, threads, job_system, o);
  // With --threads N, every clothsim row twice: on the calling thread alone, then shared over N.
  std::unique_ptr<JobSystem> pool = threads > 1 ? scenes::make_job_system(job_system, threads) : nullptr;
  std::vector<JobSystem*> jobs{nullptr};
  if (pool) jobs.push_back(pool.get());
  if (engine_arg != "all" && engine_arg != "clothsim" && engine_arg != "bullet") {
    std::cerr << "clothsim-bench: unknown engine '" << engine_arg << "'\n";
    return kExitBadInput;
  }
  std::vector<Integrator> integrators;
  if (integrator_arg == "all") {
    integrators = {Integrator::kXpbd, Integrator::kImplicitEuler, Integrator::kFastMassSpring, Integrator::kVerlet,
                   Integrator::kSymplecticEuler, Integrator::kExplicitEuler};
  } else {
    Integrator i;
    if (!integrator_from_string(integrator_arg, i)) {
      std::cerr << "clothsim-bench: unknown integrator '" << integrator_arg << "'\n";
      return kExitBadInput;
    }
    integrators = {i};
  }
  const std::vector<std::string> names = scene_arg == "all" ? scenes::scene_names() : std::vector<std::string>{scene_arg};
  std::vector<scenes::Scene> all_scenes;
  for (const std::string& name : names) {
    scenes::SceneOverrides build;
    build.solver_parts = solver_parts;
    Result<scenes::Scene> made = scenes::make_scene(name, build);
    if (!made) {
      std::cerr << "clothsim-bench: " << made.message() << "\n";
      return kExitBadInput;
    }
    for (const std::string& kv : overrides)
      if (const std::string error = apply_setting(kv, made.value()); !error.empty()) {
        std::cerr << "clothsim-bench: " << error << "\n";
        return kExitBadInput;
      }
    all_scenes.push_back(std::move(made.value()));
  }
  print_header();
  std::uint64_t combined = 1469598103934665603ull;
  int clothsim_rows = 0;
  std::uint64_t single = 0;
  bool threads_differ = false;
  for (const scenes::Scene& scene : all_scenes) {
    const std::string& name = scene.name;
    if (engine_arg != "bullet") {
      std::fprintf(stderr, "clothsim-bench: %s: reference run (xpbd, %d substeps)\n", name.c_str(), o.reference_substeps);
      GarmentSettings ref = scene.settings;
      ref.integrator = Integrator::kXpbd;
      ref.substeps = o.reference_substeps;
      ref.xpbd.passes = 2;
      const Snapshots reference = run_clothsim(scene, ref, o, true).snapshots;
      for (Integrator integrator : integrators)
        for (const Config& c : chosen_configs(integrator, scene, substeps, iterations)) {
          double trivial_speedup = 0;
          const std::vector<Row> rows = measure_clothsim(scene, c, o, &reference, jobs, &trivial_speedup);
          for (const Row& row : rows) print_row(row);
          const Row& row = rows.front();
          combined = mix(combined, row.hash);
          single = row.hash;
          ++clothsim_rows;
          if (rows.size() > 1) {
            const bool same = rows[1].hash == row.hash;
            std::fprintf(stderr, "clothsim-bench: %s %s %dx%d: %d threads (%s) %.2fx as fast as 1 (a trivially parallel loop: %.2fx)%s\n",
                         name.c_str(), row.integrator.c_str(), row.substeps, row.iterations, rows[1].threads, job_system.c_str(),
                         row.us_median / rows[1].us_median, trivial_speedup, same ? ", the same hash" : ", HASHES DIFFER");
            if (!same) threads_differ = true;
          }
        }
    }
    if (engine_arg != "clothsim" && bench::bullet_available() && name != "character") {
      const std::vector<int> passes = name.rfind("s1-flag", 0) == 0 ? std::vector<int>{1, 2, 5, 10, 20} : std::vector<int>{1, 5};
      for (int p : passes) print_row(measure_bullet(scene, p, o));
    }
  }
  const std::uint64_t result = clothsim_rows == 1 ? single : combined;
  if (clothsim_rows > 0) std::fprintf(stderr, "clothsim-bench: hash %s (%d clothsim rows)\n", hex(result).c_str(), clothsim_rows);
  if (threads_differ) {
    std::fprintf(stderr, "clothsim-bench: a row differs between 1 and %d threads\n", threads);
    return kExitHashMismatch;
  }
  if (!validate.empty() && validate != hex(result)) {
    std::fprintf(stderr, "clothsim-bench: hash mismatch: expected %s, got %s\n", validate.c_str(), hex(result).c_str());
    return kExitHashMismatch;
  }
  return kExitOk;
}

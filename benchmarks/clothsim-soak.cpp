// SPDX-License-Identifier: MIT
//
// clothsim-soak: the `character` scene for a million frames (by default), teleported 100 m away
// and back every 10 000 frames. Reports memory (max RSS) over time, NaN and reset counts, the
// worst strain right after a teleport, and the mechanical energy per window: without wind it
// must not grow. Exit 3 if a NaN ever reached the output.
#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <vector>

#include "clothsim/clothsim.h"
#include "scenes.h"

namespace {

long max_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace clothsim;
  CLI::App app{"clothsim-soak: a long run of the character scene with teleports"};
  long frames = 1000000, window = 10000;
  std::string integrator = "xpbd";
  app.add_option("--frames", frames, "frames to run")->check(CLI::Range(1L, 100000000L))->capture_default_str();
  app.add_option("--window", window, "frames between teleports and between reports")->check(CLI::Range(2L, 100000000L))->capture_default_str();
  app.add_option("--integrator", integrator, "integrator name")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "clothsim-soak: " << e.what() << "\n";
    return 2;
  }
  Result<scenes::Scene> made = scenes::make_scene("character");
  if (!made) return std::fprintf(stderr, "clothsim-soak: %s\n", made.message().c_str()), 2;
  const scenes::Scene& scene = made.value();
  GarmentSettings s = scene.settings;
  if (!integrator_from_string(integrator, s.integrator)) return std::fprintf(stderr, "clothsim-soak: unknown integrator\n"), 2;
  Garment g = Garment::create(scene.asset, s).value();
  const Real dt = 1 / scene.fps;
  Pose pose;
  long nan_frames = 0, resets = 0;
  Real worst_after_teleport = 0;
  std::vector<double> window_energy;
  double energy_sum = 0;
  long energy_count = 0;
  const long rss_start = max_rss_kb();
  long rss_after_first_window = 0;
  std::vector<double> frame_us;
  frame_us.reserve(static_cast<std::size_t>(window));
  std::printf("window,frames,rss_kb,mean_energy_j,median_us_per_frame,nan_frames,resets,worst_strain_after_teleport\n");
  const auto t_start = std::chrono::steady_clock::now();
  for (long f = 0; f < frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    // Every window the character jumps 100 m away, and back after the next one.
    const bool away = (f / window) % 2 == 1;
    if (away) pose.world = Transform(Eigen::Translation<Real, 3>(100, 0, 0)) * pose.world;
    if (f > 0 && f % window == 0) (void)g.teleport(pose);
    const auto t0 = std::chrono::steady_clock::now();
    const StepResult r = g.step(pose, dt);
    frame_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (r.has(kWarnUnstableReset)) ++resets;
    bool finite = true;
    for (const Vec3& p : g.positions()) finite &= p.allFinite();
    if (!finite) ++nan_frames;
    if (f > 0 && f % window == 0) worst_after_teleport = std::max(worst_after_teleport, structural_strain(*scene.asset, g.positions()).max);
    // Energy in the character's frame: subtract the walk's own velocity and the teleport offset.
    if (f % 10 == 0) {
      double e = 0;
      const SpringNetwork& net = scene.asset->network;
      const Vec3 walk(0, 0, scenes::kWalkSpeed);
      const Vec3 offset = away ? Vec3(100, 0, 0) : Vec3::Zero();
      for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
        const std::uint32_t v = net.particle_vertex[p];
        const Vec3 vel = g.velocities()[v] - walk;
        e += 0.5 * double(net.mass[p]) * double(vel.squaredNorm()) + double(net.mass[p]) * 9.81 * double((g.positions()[v] - offset).y());
      }
      energy_sum += e;
      ++energy_count;
    }
    if ((f + 1) % window == 0 || f + 1 == frames) {
      std::vector<double> sorted = frame_us;
      std::sort(sorted.begin(), sorted.end());
      const double mean_energy = energy_sum / double(std::max(1L, energy_count));
      window_energy.push_back(mean_energy);
      if (window_energy.size() == 1) rss_after_first_window = max_rss_kb();
      std::printf("%zu,%ld,%ld,%.5f,%.1f,%ld,%ld,%.4f\n", window_energy.size(), f + 1, max_rss_kb(), mean_energy,
                  sorted[sorted.size() / 2], nan_frames, resets, worst_after_teleport);
      std::fflush(stdout);
      frame_us.clear();
      energy_sum = 0;
      energy_count = 0;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  double first = window_energy.front(), last = window_energy.back(), highest = first;
  for (double e : window_energy) highest = std::max(highest, e);
  std::fprintf(stderr,
               "clothsim-soak: %ld frames in %.0f s; max RSS %ld kB at start, %ld kB after the first window, %ld kB at the end; "
               "%ld NaN frames, %ld resets; worst strain right after a teleport %.4f; mean energy per window %.4f J first, "
               "%.4f J last, %.4f J highest\n",
               frames, seconds, rss_start, rss_after_first_window, max_rss_kb(), nan_frames, resets, worst_after_teleport, first,
               last, highest);
  return nan_frames > 0 ? 3 : 0;
}

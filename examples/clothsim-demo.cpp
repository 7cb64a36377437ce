// SPDX-License-Identifier: MIT
//
// clothsim-demo: runs a scene (by default the embedded `character` scene), prints a summary and
// optionally writes statistics as JSON. Flags and exit codes follow docs/interfaces.md.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include "clothsim/clothsim.h"
#include "export.h"
#include "scene_options.h"
#include "job_systems.h"
#include "scenes.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitUnstable = 3;

using namespace clothsim;

int fail(const std::string& reason) {
  std::cerr << "clothsim-demo: " << reason << "\n";
  return kExitBadInput;
}

bool parse_vec3(const std::string& text, Vec3& out) {
  std::stringstream ss(text);
  std::string part;
  int i = 0;
  while (std::getline(ss, part, ',')) {
    if (i >= 3) return false;
    try {
      std::size_t used = 0;
      out[i] = std::stof(part, &used);
      if (used != part.size() || !std::isfinite(out[i])) return false;
    } catch (...) {
      return false;
    }
    ++i;
  }
  return i == 3;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size() - 1) + 0.5));
  return v[k];
}


// --info FILE [--json]: what an import found.
int print_info(const std::string& file, const io::ImportSettings& settings, bool json) {
  Result<io::ImportInfo> info = io::inspect(file, settings);
  if (!info) return fail(info.message());
  const io::ImportInfo& i = info.value();
  if (json) {
    nlohmann::json j;
    j["file"] = file;
    j["format"] = i.format;
    j["meshes"] = nlohmann::json::array();
    for (const auto& m : i.meshes) j["meshes"].push_back({{"name", m.name}, {"vertices", m.vertices}, {"triangles", m.triangles}, {"bones", m.bones}});
    j["vertices"] = i.vertices;
    j["triangles"] = i.triangles;
    j["joints"] = i.joints;
    j["bones"] = i.bones;
    j["weighted_bones"] = i.weighted_bones;
    j["nodes"] = i.nodes;
    j["clips"] = nlohmann::json::array();
    for (const auto& c : i.clips)
      j["clips"].push_back({{"name", c.name}, {"duration_s", c.duration_s}, {"ticks_per_second", c.ticks_per_second}, {"channels", c.channels}});
    j["warnings"] = i.warnings;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%s (%s): %zu meshes, %zu vertices, %zu triangles\n", file.c_str(), i.format.c_str(), i.meshes.size(), i.vertices, i.triangles);
  for (const auto& m : i.meshes) std::printf("  mesh %-28s %6zu vertices %6zu triangles %3zu bones\n", m.name.c_str(), m.vertices, m.triangles, m.bones);
  std::printf("  skeleton: %zu joints, %zu bones (%zu weighted), %zu nodes in the file\n", i.joints, i.bones, i.weighted_bones, i.nodes);
  for (std::size_t c = 0; c < i.clips.size(); ++c)
    std::printf("  clip %zu '%s': %.3f s (%.0f ticks/s, %zu channels)\n", c, i.clips[c].name.c_str(), i.clips[c].duration_s,
                i.clips[c].ticks_per_second, i.clips[c].channels);
  for (const std::string& w : i.warnings) std::printf("  warning: %s\n", w.c_str());
  return kExitOk;
}

void progress(int done, int total) {
  const int width = 40;
  const int filled = total > 0 ? done * width / total : width;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d frames", filled, "########################################", width - filled, "",
               done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"clothsim-demo: garments on a walking character, and the standard benchmark scenes"};
  scenes::SceneOptions scene_options;
  scenes::add_scene_options(app, scene_options);
  int frames = -1;
  double fps = 60;
  std::string stats_json, integrator_name, wind_text;
  int substeps = 0, iterations = 0;
  std::uint32_t seed = 1;
  bool quiet = false;
  std::string info_file;
  bool info_json = false;
  int threads = 1;
  std::string job_system = "auto";
  std::string integrator_names;
  for (const IntegratorInfo& info : integrators()) integrator_names += (integrator_names.empty() ? "" : ", ") + std::string(info.name);
  app.add_option("--frames", frames, "frames to simulate (default: the scene's)")->check(CLI::Range(1, 100000000));
  app.add_option("--fps", fps, "frames per second")->check(CLI::Range(0.1, 100000.0))->capture_default_str();
  app.add_option("--integrator", integrator_name, integrator_names);
  app.add_option("--substeps", substeps, "sub-steps per frame")->check(CLI::Range(1, 1000));
  app.add_option("--iterations", iterations, "constraint passes / CG cap / local-global iterations")->check(CLI::Range(1, 100000));
  app.add_option("--wind", wind_text, "wind velocity X,Y,Z in m/s");
  app.add_option("--seed", seed, "seed of the wind's gusts and turbulence");
  app.add_option("--stats-json", stats_json, "write statistics to this JSON file");
  app.add_flag("--quiet", quiet, "no progress bar or summary table");
  app.add_option("--threads", threads, "threads in all, the caller included, that share each step (a garment built with --solver-parts > 1)")
      ->check(CLI::Range(1, 256));
  app.add_option("--job-system", job_system, "with --threads: pool (the library's ThreadPool), tbb (TbbJobSystem), or auto (tbb when built with it)")
      ->capture_default_str();
  app.add_option("--info", info_file, "print what importing this file finds, and exit");
  std::string export_target, fitted_out, body_out;
  app.add_option("--fitted-out", fitted_out, "write the garment as it is bound (body frame, metres, +Y up) to FILE.obj");
  app.add_option("--body-out", body_out, "write the body's bind-pose mesh (metres, +Y up) to FILE.obj");
  app.add_option("--export", export_target, "write the garment's animation: FILE.glb, or DIR/frame_%04d.obj");
  app.add_flag("--json", info_json, "with --info: as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "clothsim-demo: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }

  if (!info_file.empty()) {
    io::ImportSettings import;
    if (!io::units_from_string(scene_options.body_units, import.units)) return fail("--body-units must be m, dm, cm or mm");
    if (!io::up_axis_from_string(scene_options.body_up, import.up)) return fail("--body-up must be x, y or z");
    import.meshes = scene_options.body_meshes;
    return print_info(info_file, import, info_json);
  }
  Result<scenes::Scene> made = scenes::make_scene(app, scene_options);
  if (!made) return fail(made.message());
  scenes::Scene& scene = made.value();

  GarmentSettings settings = scene.settings;
  if (!integrator_name.empty() && !integrator_from_string(integrator_name, settings.integrator))
    return fail("unknown integrator '" + integrator_name + "'");
  if (substeps > 0) settings.substeps = substeps;
  if (iterations > 0) set_iterations(settings, iterations);
  if (!wind_text.empty()) {
    if (!parse_vec3(wind_text, settings.wind.velocity)) return fail("--wind needs X,Y,Z in m/s, got '" + wind_text + "'");
    settings.wind.seed = seed;
    settings.wind.gust_amplitude = 0.3f;
    settings.wind.turbulence = 0.2f;
  }
  if (frames < 0) frames = scene.frames;

  if (!fitted_out.empty())
    if (Status s = io::write_obj(fitted_out, scene.asset->mesh, "clothsim-demo --fitted-out: " + scene.description); !s) return fail(s.message());
  if (!body_out.empty()) {
    if (!scene.body) return fail("--body-out: scene " + scene.name + " has no body");
    if (Status s = io::write_obj(body_out, scene.body->skin.mesh, "clothsim-demo --body-out: " + scene.name); !s) return fail(s.message());
  }

  Result<Garment> created = Garment::create(scene.asset, settings);
  if (!created) return fail(created.message());
  // One garment, or an outfit (--garment given several times): the scene's garment innermost.
  Outfit outfit;
  if (Status s = outfit.add(std::move(created.value())); !s) return fail(s.message());
  for (std::size_t i = 0; i < scene.outer_layers.size(); ++i) {
    Result<Garment> layer = Garment::create(scene.outer_layers[i], settings);
    if (!layer) return fail("--garment " + scene.outer_layer_names[i] + ": " + layer.message());
    if (Status s = outfit.add(std::move(layer.value())); !s) return fail(s.message());
  }
  for (std::size_t i = 0; i < outfit.size(); ++i)
    if (Status s = outfit.layer(i).set_body_collider(scene.body_collider); !s) return fail(s.message());
  if (outfit.size() > 1 && (threads > 1 || !export_target.empty()))
    return fail(std::string(threads > 1 ? "--threads" : "--export") + " applies to one garment, not to an outfit");
  Garment& garment = outfit.layer(0);
  if (const std::string why = scenes::resolve_job_system(job_system); !why.empty()) return fail(why);
  const std::unique_ptr<JobSystem> jobs = threads > 1 ? scenes::make_job_system(job_system, threads) : nullptr;
  const GarmentAsset& asset = *scene.asset;

  const bool tty = !quiet && isatty(STDERR_FILENO);
  const Real dt = static_cast<Real>(1.0 / fps);
  Pose pose;
  std::vector<double> frame_ms;
  frame_ms.reserve(static_cast<std::size_t>(frames));
  StageTimings stage_sum;
  double render_us = 0;  // the render mesh's update (--sim-vertices), not in StageTimings
  Real peak_strain = 0, max_penetration = 0;
  Real render_max_penetration = 0;  // --sim-vertices, --lod-switch: the drawn mesh's, on loose cloth
  Real render_excess_penetration = 0;  // the same, beyond the deepest of each drawn vertex's three corners
  std::vector<Vec3> loose_drawn;
  std::vector<std::uint32_t> loose_drawn_index;
  std::vector<Real> drawn_depth, corner_depth;
  std::size_t self_intersections_max = 0, self_intersections_last = 0;  // measured for --stats-json only: it costs
  Real max_body_penetration = 0;  // the same: the body skinned and indexed every frame
  std::size_t layer_penetrations_max = 0;  // an outfit's: outer vertices under inner garments
  std::vector<Real> layer_peak_strain(outfit.size(), 0), layer_body_penetration(outfit.size(), 0);
  std::vector<Vec3> body_positions;
  bool nan = false;
  std::uint32_t all_warnings = 0;
  demo::Recording recording;
  recording.fps = fps;
  // --sim-vertices: the given garment drawn on the simulated coarse one, updated in the frame.
  std::optional<RenderMesh> render;
  // --lod-switch: the scene's asset and a second level, switched at scene.lod_frame, the garment
  // drawn on whichever is active; the stats follow the active level.
  std::optional<GarmentLod> lod;
  if (scene.lod_level) {
    if (outfit.size() > 1 || threads > 1) return fail("--lod-switch applies to one garment on one thread");
    LodSettings lod_settings;
    lod_settings.garment = settings;
    lod_settings.render = scene.render_settings;
    Result<GarmentLod> made = GarmentLod::create({scene.asset, scene.lod_level}, *scene.render_mesh, lod_settings);
    if (!made) return fail("--lod-switch: " + made.message());
    lod = std::move(made.value());
    for (std::size_t level = 0; level < lod->level_count(); ++level)
      if (Status s = lod->level_garment(level).set_body_collider(scene.body_collider); !s) return fail(s.message());
  }
  const auto layer_of = [&](std::size_t i) -> const Garment& { return i == 0 && lod ? lod->garment() : outfit.layer(i); };
  if (scene.render_mesh && !lod) {
    Result<RenderMesh> made = RenderMesh::create(scene.asset, *scene.render_mesh, scene.render_settings);
    if (!made) return fail("--sim-vertices: " + made.message());
    render = std::move(made.value());
    if (Status s = scenes::learn_render_detail(scene, settings, fps, *render); !s) return fail(s.message());  // before the run
  }
  recording.triangles = scene.render_mesh ? scene.render_mesh->triangles : asset.mesh.triangles;
  if (!export_target.empty() && export_target.find(".glb") == std::string::npos && export_target.find('%') == std::string::npos)
    return fail("--export needs FILE.glb or a pattern like DIR/frame_%04d.obj, got '" + export_target + "'");
  for (int f = 0; f < frames; ++f) {
    scene.pose_at(double(f + 1) / fps, pose);
    const auto t0 = std::chrono::steady_clock::now();
    if (lod && f == scene.lod_frame)
      if (Status s = lod->set_level(1); !s) return fail(s.message());
    const StepResult r = lod ? lod->step(pose, dt)
                         : jobs ? garment.step(pose, dt, *jobs)
                         : outfit.size() > 1 ? outfit.step(pose, dt)
                                             : garment.step(pose, dt);
    const auto t_render = std::chrono::steady_clock::now();
    if (render && r.ok())
      if (Status s = render->update(garment); !s) return fail(s.message());
    const auto t1 = std::chrono::steady_clock::now();
    if (render) render_us += std::chrono::duration<double, std::micro>(t1 - t_render).count();
    if (!r.ok()) return fail(std::string("step failed: ") + r.message);
    all_warnings |= r.warnings;
    frame_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    const Garment& active = layer_of(0);
    for (std::size_t i = 0; i < outfit.size(); ++i) {  // an outfit's stages: every layer's together
      const Garment& layer = layer_of(i);
      const StageTimings& st = layer.timings();
      stage_sum.skin_us += st.skin_us;
      stage_sum.proxies_us += st.proxies_us;
      stage_sum.solve_us += st.solve_us;
      stage_sum.collide_us += st.collide_us;
      stage_sum.normals_us += st.normals_us;
      stage_sum.total_us += st.total_us;
      for (const Vec3& p : layer.positions()) nan |= !p.allFinite();
      layer_peak_strain[i] = std::max(layer_peak_strain[i], structural_strain(layer.asset(), layer.positions()).max);
    }
    peak_strain = layer_peak_strain[0];
    if (f >= 10) max_penetration = std::max(max_penetration, clothsim::max_penetration(active));
    if (f >= 10 && (lod || render)) {  // the drawn vertices on loose cloth only: a tight region's skin may dip into a proxy
      const RenderMesh& drawn = lod ? lod->render() : *render;
      const Span<const Vec3> drawn_positions = lod ? lod->positions() : render->positions();  // blended after a switch
      const SpringNetwork& net = active.asset().network;
      loose_drawn.clear();
      loose_drawn_index.clear();
      for (std::size_t v = 0; v < drawn.vertex_count(); ++v) {
        const EmbeddedPoint& e = drawn.embedding()[v];
        if (net.is_dynamic_vertex(e.corner[0]) && net.is_dynamic_vertex(e.corner[1]) && net.is_dynamic_vertex(e.corner[2]))
          loose_drawn.push_back(drawn_positions[v]), loose_drawn_index.push_back(static_cast<std::uint32_t>(v));
      }
      drawn_depth.resize(loose_drawn.size());
      corner_depth.resize(active.positions().size());
      clothsim::penetration_depths(active, loose_drawn, Span<Real>(drawn_depth));
      clothsim::penetration_depths(active, active.positions(), Span<Real>(corner_depth));
      for (std::size_t k = 0; k < loose_drawn.size(); ++k) {
        const EmbeddedPoint& e = drawn.embedding()[loose_drawn_index[k]];
        const Real corners = std::max({corner_depth[e.corner[0]], corner_depth[e.corner[1]], corner_depth[e.corner[2]]});
        render_max_penetration = std::max(render_max_penetration, drawn_depth[k]);
        render_excess_penetration = std::max(render_excess_penetration, drawn_depth[k] - corners);
      }
    }
    if (!stats_json.empty()) {
      self_intersections_last = clothsim::self_intersections(active);
      if (f >= 10) self_intersections_max = std::max(self_intersections_max, self_intersections_last);
      if (f >= 10 && scene.body) {
        skin_mesh(scene.body->skin, scene.body->skeleton, pose, SkinningMethod::kLinearBlend, body_positions);
        for (std::size_t i = 0; i < outfit.size(); ++i)
          layer_body_penetration[i] = std::max(layer_body_penetration[i], clothsim::max_body_penetration(layer_of(i), body_positions,
                                                                                                         scene.body->skin.mesh.triangles));
        max_body_penetration = *std::max_element(layer_body_penetration.begin(), layer_body_penetration.end());
      }
      if (f >= 10) {
        std::size_t under = 0;
        for (std::size_t o = 1; o < outfit.size(); ++o)
          for (std::size_t i = 0; i < o; ++i)
            under += clothsim::layer_penetrations(outfit.layer(o), outfit.layer(i), settings.collision.thickness);
        layer_penetrations_max = std::max(layer_penetrations_max, under);
      }
    }
    if (tty && (f % 10 == 9 || f + 1 == frames)) progress(f + 1, frames);
    if (!export_target.empty()) {
      const Span<const Vec3> p = lod ? lod->positions() : render ? render->positions() : garment.positions();
      const Span<const Vec3> nn = lod ? lod->normals() : render ? render->normals() : garment.normals();
      recording.positions.emplace_back(p.begin(), p.end());
      recording.normals.emplace_back(nn.begin(), nn.end());
    }
  }
  if (!export_target.empty())
    if (Status s = demo::export_recording(recording, export_target); !s) return fail(s.message());
  const Garment& last_garment = layer_of(0);
  const StrainStats last = structural_strain(last_garment.asset(), last_garment.positions());
  const double median = percentile(frame_ms, 0.5), p95 = percentile(frame_ms, 0.95);
  const RegionMap& regions = asset.regions;
  const std::vector<std::string> warnings = [&] {
    std::vector<std::string> w = scene.warnings;
    w.insert(w.end(), asset.warnings.begin(), asset.warnings.end());
    for (const std::string& s : clothsim::warning_names(all_warnings)) w.push_back(s);
    return w;
  }();

  if (!quiet) {
    const double n = frames;
    std::printf("\nclothsim %s — scene %s: %s\n", version_string(), scene.name.c_str(), scene.description.c_str());
    std::printf("  %-28s %zu (tight %zu, control %zu, loose %zu, sleeve %zu)\n", "garment vertices", asset.vertex_count(),
                regions.count(VertexClass::kTight), regions.count(VertexClass::kControl), regions.count(VertexClass::kLoose),
                regions.sleeve_count());
    if (render) std::printf("  %-28s %zu, drawn on the simulated %zu\n", "render vertices", render->vertex_count(), asset.vertex_count());
    if (scene.body) std::printf("  %-28s %zu vertices, %zu joints\n", "body", scene.body->skin.mesh.positions.size(), scene.body->skeleton.joint_count());
    std::printf("  %-28s %zu springs, %zu tethers, %zu proxies\n", "network", asset.network.spring_count(),
                asset.network.tethers.size(), asset.proxies.size());
    std::printf("  %-28s %s, %d substeps, %d iterations, %d frames at %.0f fps\n", "solver", to_string(settings.integrator),
                settings.substeps, clothsim::iterations(settings), frames, fps);
    std::printf("  %-28s %.3f ms median, %.3f ms p95\n", "time per frame", median, p95);
    std::printf("  %-28s skin %.1f | proxies %.1f | solve %.1f | collide %.1f | normals %.1f us\n", "per-stage mean",
                stage_sum.skin_us / n, stage_sum.proxies_us / n, stage_sum.solve_us / n, stage_sum.collide_us / n,
                stage_sum.normals_us / n);
    std::printf("  %-28s max %.4f, mean %.5f (last frame), peak %.4f\n", "strain", last.max, last.mean, peak_strain);
    std::printf("  %-28s %.2f mm\n", "max penetration", 1000.0 * max_penetration);
    if (lod || render)
      std::printf("  %-28s %.2f mm (%.2f mm beyond its corners')\n", "drawn mesh's max penetration", 1000.0 * render_max_penetration,
                  1000.0 * render_excess_penetration);
    std::printf("  %-28s %.4f m/s\n", "rms velocity (last frame)", rms_velocity(last_garment));
    for (const auto& [name, value] : scene.facts) std::printf("  %-28s %g\n", name.c_str(), value);
    if (scene.fit)
      std::printf("  %-28s %.2f s, %d iterations, scale %.3g, %zu inside, max stretch %.3f\n", "fit", scene.fit->seconds,
                  scene.fit->iterations, double(scene.fit->scale * scene.fit->unit_scale), scene.fit->inside_vertices,
                  double(scene.fit->max_stretch));
    std::printf("  %-28s %s\n", "warnings", warnings.empty() ? "none" : "");
    for (const std::string& w : warnings) std::printf("    - %s\n", w.c_str());
  }

  if (!stats_json.empty()) {
    nlohmann::json j;
    j["scene"] = scene.name;
    j["frames"] = frames;
    j["fps"] = fps;
    j["vertices"] = asset.vertex_count();
    j["render_vertices"] = lod ? lod->render().vertex_count() : render ? render->vertex_count() : asset.vertex_count();
    if (lod) {
      j["lod_switch_frame"] = scene.lod_frame;
      j["lod_vertices"] = scene.lod_level->vertex_count();
    }
    j["tight_vertices"] = regions.count(VertexClass::kTight);
    j["loose_vertices"] = regions.count(VertexClass::kLoose);
    j["control_points"] = regions.count(VertexClass::kControl);
    j["sleeve_vertices"] = regions.sleeve_count();
    j["springs"] = asset.network.spring_count();
    j["tethers"] = asset.network.tethers.size();
    j["proxies"] = asset.proxies.size();
    j["integrator"] = to_string(settings.integrator);
    j["substeps"] = settings.substeps;
    j["iterations"] = clothsim::iterations(settings);
    j["threads"] = jobs ? jobs->thread_count() : 1;
    j["solver_parts"] = asset.network.solver_parts;
    j["ms_per_frame_median"] = median;
    j["ms_per_frame_p95"] = p95;
    const double n = frames;
    j["stage_us_mean"] = {{"skin", stage_sum.skin_us / n},       {"proxies", stage_sum.proxies_us / n},
                          {"solve", stage_sum.solve_us / n},     {"collide", stage_sum.collide_us / n},
                          {"normals", stage_sum.normals_us / n}, {"total", stage_sum.total_us / n},
                          {"render", render_us / n}};
    j["max_strain"] = last.max;
    j["peak_strain"] = peak_strain;
    j["mean_strain"] = last.mean;
    j["max_penetration_m"] = max_penetration;
    if (lod || render) {
      j["render_max_penetration_m"] = render_max_penetration;
      j["render_excess_penetration_m"] = render_excess_penetration;
    }
    j["max_body_penetration_m"] = scene.body ? nlohmann::json(max_body_penetration) : nlohmann::json(nullptr);
    j["self_collision"] = settings.self_collision.enabled;
    j["body_collider"] = scene_options.body_collider;
    j["layer_penetrations_max"] = layer_penetrations_max;
    nlohmann::json layers = nlohmann::json::array();
    for (std::size_t i = 0; i < outfit.size(); ++i) {
      const Garment& g = outfit.layer(i);
      layers.push_back({{"name", i == 0 ? (scene_options.garments.empty() ? scene.name : scene_options.garments[0]) : scene.outer_layer_names[i - 1]},
                        {"vertices", g.asset().vertex_count()},
                        {"max_strain", structural_strain(g.asset(), g.positions()).max},
                        {"peak_strain", layer_peak_strain[i]},
                        {"max_body_penetration_m", scene.body ? nlohmann::json(layer_body_penetration[i]) : nlohmann::json(nullptr)}});
    }
    j["garments"] = layers;
    j["self_intersections_max"] = self_intersections_max;
    j["self_intersections_last"] = self_intersections_last;
    j["rms_velocity_last_frame"] = rms_velocity(last_garment);
    j["nan"] = nan;
    j["warnings"] = warnings;
    if (scene.fit) {
      const FitReport& f = *scene.fit;
      nlohmann::json openings = nlohmann::json::array();
      for (const FitOpening& o : f.openings)
        openings.push_back({{"name", o.name}, {"matched", o.matched}, {"error_m", o.error}, {"surrounds_landmark", o.surrounds_landmark},
                            {"vertices", o.vertex_count}});
      j["fit"] = {{"seconds", f.seconds},          {"iterations", f.iterations},     {"settled", f.settled},
                  {"registration", f.registration}, {"unit_scale", f.unit_scale},    {"scale", f.scale},
                  {"grading", f.grading},           {"inside_vertices", f.inside_vertices}, {"max_depth_m", f.max_depth},
                  {"mean_gap_m", f.mean_gap},       {"max_gap_m", f.max_gap},        {"mean_stretch", f.mean_stretch},
                  {"max_stretch", f.max_stretch},   {"openings", openings},          {"warnings", f.warnings}};
    }
    if (!scene.facts.empty()) {
      j["scene_facts"] = nlohmann::json::object();
      for (const auto& [name, value] : scene.facts) j["scene_facts"][name] = value;
    }
    std::ofstream out(stats_json);
    if (!out) return fail("cannot write '" + stats_json + "'");
    out << j.dump(2) << "\n";
  }
  return (all_warnings & kWarnUnstableReset) || nan ? kExitUnstable : kExitOk;
}

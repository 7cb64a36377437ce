// SPDX-License-Identifier: MIT
//
// clothsim-viewer: plays a scene in real time (GLFW + OpenGL 3.3 + Dear ImGui). Orbit camera (drag
// to turn, scroll to zoom), sliders for wind, stiffness, substeps and the integrator, overlays for
// regions (tight / control / loose), proxies, springs, contacts and self-crossing triangles (drawn through the library's
// DebugRenderer), and a per-stage timing panel. The camera frames the character, whatever its size.
// --screenshot FILE.png --frames N renders offscreen after N frames and exits; --record DIR
// --frames N writes every frame as DIR/frame_NNNN.png (both work under Xvfb with Mesa's software
// renderer).
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <stb_image_write.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "clothsim/clothsim.h"
#include "scene_options.h"
#include "scenes.h"

namespace {

using namespace clothsim;

constexpr int kExitOk = 0, kExitBadInput = 2;

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour;
uniform mat4 view_projection;
out vec3 v_normal;
out vec3 v_colour;
void main() {
  gl_Position = view_projection * vec4(position, 1.0);
  v_normal = normal;
  v_colour = colour;
})";

const char* kFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec3 v_colour;
uniform int lit;
out vec4 frag;
void main() {
  if (lit == 0) { frag = vec4(v_colour, 1.0); return; }
  vec3 n = normalize(v_normal);
  vec3 light = normalize(vec3(0.4, 0.8, 0.5));
  float diffuse = abs(dot(n, light));  // cloth is two-sided
  frag = vec4(v_colour * (0.25 + 0.75 * diffuse), 1.0);
})";

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    std::fprintf(stderr, "clothsim-viewer: shader: %s\n", log);
  }
  return s;
}

// A dynamic vertex buffer of positions, normals and colours, drawn as triangles or lines.
struct DrawBuffer {
  GLuint vao = 0, vbo[3] = {0, 0, 0}, ebo = 0;
  GLsizei count = 0;
  void create() {
    glGenVertexArrays(1, &vao);
    glGenBuffers(3, vbo);
    glGenBuffers(1, &ebo);
    glBindVertexArray(vao);
    for (GLuint i = 0; i < 3; ++i) {
      glBindBuffer(GL_ARRAY_BUFFER, vbo[i]);
      glEnableVertexAttribArray(i);
      glVertexAttribPointer(i, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
  }
  void upload(const std::vector<Vec3>& x, const std::vector<Vec3>& n, const std::vector<Vec3>& c, const std::vector<std::uint32_t>& idx) {
    glBindVertexArray(vao);
    const std::vector<Vec3>* arrays[3] = {&x, &n, &c};
    for (int i = 0; i < 3; ++i) {
      glBindBuffer(GL_ARRAY_BUFFER, vbo[i]);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(arrays[i]->size() * sizeof(Vec3)), arrays[i]->data(), GL_DYNAMIC_DRAW);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * 4), idx.data(), GL_DYNAMIC_DRAW);
    count = static_cast<GLsizei>(idx.size());
  }
  void draw(GLenum mode) const {
    glBindVertexArray(vao);
    glDrawElements(mode, count, GL_UNSIGNED_INT, nullptr);
  }
};

Mat4 perspective(Real fov_y, Real aspect, Real near, Real far) {
  const Real f = 1 / std::tan(fov_y / 2);
  Mat4 m = Mat4::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

Mat4 look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized(), s = f.cross(up).normalized(), u = s.cross(f);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Vec3 to_colour(DebugColor c) { return Vec3(Real(c.r), Real(c.g), Real(c.b)) / Real(255); }

// The library's debug drawing into two buffers: lines, and flat-shaded triangles.
struct ViewerDebugRenderer : DebugRenderer {
  std::vector<Vec3> line_x, line_colour, tri_x, tri_n, tri_colour;
  std::vector<std::uint32_t> line_idx, tri_idx;
  void clear() {
    for (auto* v : {&line_x, &line_colour, &tri_x, &tri_n, &tri_colour}) v->clear();
    line_idx.clear();
    tri_idx.clear();
  }
  void draw_line(const Vec3& a, const Vec3& b, DebugColor c) override {
    for (const Vec3& p : {a, b}) {
      line_idx.push_back(static_cast<std::uint32_t>(line_x.size()));
      line_x.push_back(p);
      line_colour.push_back(to_colour(c));
    }
  }
  void draw_triangle(const Vec3& a, const Vec3& b, const Vec3& c, DebugColor colour) override {
    const Vec3 n = (b - a).cross(c - a).normalized();
    for (const Vec3& p : {a, b, c}) {
      tri_idx.push_back(static_cast<std::uint32_t>(tri_x.size()));
      tri_x.push_back(p);
      tri_n.push_back(n);
      tri_colour.push_back(to_colour(colour));
    }
  }
};

// The distance at which a box of this size fills about 85 % of the frame's height (or width).
Real fit_distance(const Aabb& box, Real fov_y, Real aspect) {
  const Vec3 size = box.max - box.min;
  const Real t = std::tan(fov_y / 2);
  const Real wide = std::max(size.x(), size.z());
  return std::max(size.y() / (2 * t), wide / (2 * t * aspect)) / Real(0.85) + wide / 2;
}

bool save_png(const std::string& path, int width, int height) {
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width * height * 4));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  stbi_flip_vertically_on_write(1);
  return stbi_write_png(path.c_str(), width, height, 4, pixels.data(), width * 4) != 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"clothsim-viewer: watch a scene in real time"};
  scenes::SceneOptions scene_options;
  scenes::add_scene_options(app, scene_options);
  std::string screenshot, record, wind_text;
  int frames = 120, width = 1280, height = 720;
  app.add_option("--wind", wind_text, "initial wind X,Y,Z (m/s)");
  std::string integrator_name;
  std::vector<std::string> show;
  app.add_option("--show", show, "overlays to start with: regions, proxies, springs, contacts, self-intersections (the DebugRenderer's)")
      ->check(CLI::IsMember({"regions", "proxies", "springs", "contacts", "self-intersections"}))
      ->delimiter(',');
  int substeps = 0, iterations = 0;
  app.add_option("--integrator", integrator_name, "integrator (the demo's names)");
  app.add_option("--substeps", substeps, "sub-steps per frame")->check(CLI::Range(1, 1000));
  app.add_option("--iterations", iterations, "constraint passes / CG cap / local-global iterations")->check(CLI::Range(1, 100000));
  app.add_option("--screenshot", screenshot, "render offscreen after --frames frames into this PNG and exit");
  app.add_option("--record", record, "render offscreen, write every frame as DIR/frame_NNNN.png and exit after --frames frames");
  app.add_option("--frames", frames, "frames before the screenshot, or frames recorded")->check(CLI::Range(1, 1000000))->capture_default_str();
  app.add_option("--size", width, "window width (height is 9/16 of it)")->check(CLI::Range(64, 8192));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "clothsim-viewer: " << e.what() << "\n";
    return kExitBadInput;
  }
  height = width * 9 / 16;
  const bool offscreen = !screenshot.empty() || !record.empty();
  if (!record.empty()) {
    std::error_code error;
    std::filesystem::create_directories(record, error);
    if (error) return std::fprintf(stderr, "clothsim-viewer: cannot create '%s'\n", record.c_str()), kExitBadInput;
  }
  Result<scenes::Scene> made = scenes::make_scene(app, scene_options);
  if (!made) return std::fprintf(stderr, "clothsim-viewer: %s\n", made.message().c_str()), kExitBadInput;
  scenes::Scene& scene = made.value();
  if (scene.lod_level)  // a scripted switch is the demo's measurement; the viewer draws one level
    return std::fprintf(stderr, "clothsim-viewer: --lod-switch is clothsim-demo's (the viewer shows --sim-vertices)\n"), kExitBadInput;
  GarmentSettings settings = scene.settings;
  if (!integrator_name.empty() && !integrator_from_string(integrator_name, settings.integrator))
    return std::fprintf(stderr, "clothsim-viewer: unknown integrator '%s'\n", integrator_name.c_str()), kExitBadInput;
  if (substeps > 0) settings.substeps = substeps;
  if (iterations > 0) set_iterations(settings, iterations);
  if (!wind_text.empty()) {
    Vec3 w;
    if (std::sscanf(wind_text.c_str(), "%f,%f,%f", &w.x(), &w.y(), &w.z()) != 3 || !w.allFinite())
      return std::fprintf(stderr, "clothsim-viewer: --wind needs X,Y,Z\n"), kExitBadInput;
    settings.wind.velocity = w;
    settings.wind.gust_amplitude = 0.3f;
    settings.wind.turbulence = 0.2f;
  }
  // One garment, or an outfit (--garment given several times), the scene's garment innermost.
  Outfit outfit;
  for (std::size_t i = 0; i <= scene.outer_layers.size(); ++i) {
    Result<Garment> created = Garment::create(i == 0 ? scene.asset : scene.outer_layers[i - 1], settings);
    if (!created) return std::fprintf(stderr, "clothsim-viewer: %s\n", created.message().c_str()), kExitBadInput;
    Status s = outfit.add(std::move(created.value()));
    if (s) s = outfit.layer(i).set_body_collider(scene.body_collider);
    if (!s) return std::fprintf(stderr, "clothsim-viewer: %s\n", s.message().c_str()), kExitBadInput;
  }
  Garment& garment = outfit.layer(0);

  if (!glfwInit()) return std::fprintf(stderr, "clothsim-viewer: no display (try xvfb-run)\n"), kExitBadInput;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  if (offscreen) glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(width, height, "clothsim", nullptr, nullptr);
  if (window == nullptr) {
    glfwTerminate();
    return std::fprintf(stderr, "clothsim-viewer: cannot create an OpenGL 3.3 window\n"), kExitBadInput;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330");

  const GLuint program = glCreateProgram();
  glAttachShader(program, compile(GL_VERTEX_SHADER, kVertexShader));
  glAttachShader(program, compile(GL_FRAGMENT_SHADER, kFragmentShader));
  glLinkProgram(program);
  DrawBuffer body_draw, cloth_draw, lines_draw, triangles_draw;
  for (DrawBuffer* b : {&body_draw, &cloth_draw, &lines_draw, &triangles_draw}) b->create();
  std::vector<DrawBuffer> layer_draw(outfit.size() - 1);  // an outfit's outer garments
  std::vector<std::vector<std::uint32_t>> layer_idx(layer_draw.size());
  for (std::size_t i = 0; i < layer_draw.size(); ++i) {
    layer_draw[i].create();
    for (const Triangle& t : outfit.layer(i + 1).asset().mesh.triangles) layer_idx[i].insert(layer_idx[i].end(), {t.v[0], t.v[1], t.v[2]});
  }

  const GarmentAsset& asset = *scene.asset;
  // --sim-vertices: the given garment is drawn, on the simulated coarse one.
  std::optional<RenderMesh> render;
  if (scene.render_mesh) {
    Result<RenderMesh> made = RenderMesh::create(scene.asset, *scene.render_mesh, scene.render_settings);
    if (!made) return std::fprintf(stderr, "clothsim-viewer: --sim-vertices: %s\n", made.message().c_str()), kExitBadInput;
    render = std::move(made.value());
    if (Status s = scenes::learn_render_detail(scene, settings, scene.fps, *render); !s)
      return std::fprintf(stderr, "clothsim-viewer: %s\n", s.message().c_str()), kExitBadInput;
  }
  std::vector<std::uint32_t> cloth_idx, body_idx;
  for (const Triangle& t : render ? scene.render_mesh->triangles : asset.mesh.triangles)
    cloth_idx.insert(cloth_idx.end(), {t.v[0], t.v[1], t.v[2]});
  if (scene.body) {
    std::vector<std::uint8_t> hidden(scene.body->skin.mesh.positions.size(), 0);
    for (std::uint32_t v : scene.hidden_body_vertices) hidden[v] = 1;
    for (const Triangle& t : scene.body->skin.mesh.triangles)
      if (!(hidden[t.v[0]] && hidden[t.v[1]] && hidden[t.v[2]])) body_idx.insert(body_idx.end(), {t.v[0], t.v[1], t.v[2]});
  }
  const auto shown = [&](const char* overlay) { return std::find(show.begin(), show.end(), overlay) != show.end(); };
  bool show_regions = shown("regions"), show_proxies = shown("proxies"), show_springs = shown("springs"),
       show_contacts = shown("contacts"), show_crossings = shown("self-intersections"), paused = false;
  // The integrators as the library lists them (its registry).
  std::vector<const char*> integrator_names;
  int integrator = 0;
  for (const IntegratorInfo& info : integrators()) {
    if (info.integrator == settings.integrator) integrator = static_cast<int>(integrator_names.size());
    integrator_names.push_back(info.name);
  }
  int iterations_slider = clothsim::iterations(settings);
  constexpr Real kFovY = 0.8f;
  float yaw = 0.6f, pitch = 0.15f, zoom = 1;
  Real distance = 0;  // fitted to the first frame's bounds
  double last_x = 0, last_y = 0;
  Pose pose;
  std::vector<Vec3> body_x, body_n, colours;
  ViewerDebugRenderer debug;
  double sim_time = 0;
  int frame = 0;
  const Real dt = 1 / scene.fps;
  while (!glfwWindowShouldClose(window)) {
    glfwPollEvents();
    if (!paused) {
      sim_time += double(dt);
      scene.pose_at(sim_time, pose);
      (void)outfit.step(pose, dt);
      ++frame;
    }
    // Orbit camera following the cloth.
    if (!offscreen && !ImGui::GetIO().WantCaptureMouse) {
      double mx, my;
      glfwGetCursorPos(window, &mx, &my);
      if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
        yaw += 0.01f * float(mx - last_x);
        pitch = std::clamp(pitch + 0.01f * float(my - last_y), -1.4f, 1.4f);
      }
      last_x = mx;
      last_y = my;
      zoom = std::clamp(zoom * (1 - 0.1f * ImGui::GetIO().MouseWheel), 0.05f, 20.0f);
    }
    if (scene.body) skin_mesh(scene.body->skin, scene.body->skeleton, pose, SkinningMethod::kLinearBlend, body_x, &body_n);
    // The camera looks at the character (the body, else the cloth) and is fitted to its size once.
    Aabb box = compute_bounds(garment.positions());
    for (std::size_t i = 1; i < outfit.size(); ++i) box.grow(compute_bounds(outfit.layer(i).positions()));
    if (scene.body) box.grow(compute_bounds(body_x));
    int fw, fh;
    glfwGetFramebufferSize(window, &fw, &fh);
    const Real aspect = Real(fw) / Real(std::max(1, fh));
    if (distance == 0) distance = fit_distance(box, kFovY, aspect);
    const Vec3 target = box.center();
    const Vec3 eye = target + zoom * distance * Vec3(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
    const Real far = 4 * zoom * distance + 10, near = std::max(Real(1e-3), far * Real(1e-4));
    const Mat4 vp = perspective(kFovY, aspect, near, far) * look_at(eye, target, Vec3::UnitY());

    glViewport(0, 0, fw, fh);
    glClearColor(0.93f, 0.94f, 0.96f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glUseProgram(program);
    glUniformMatrix4fv(glGetUniformLocation(program, "view_projection"), 1, GL_FALSE, vp.data());
    glUniform1i(glGetUniformLocation(program, "lit"), 1);
    if (scene.body) {
      colours.assign(body_x.size(), Vec3(0.55f, 0.55f, 0.58f));
      body_draw.upload(body_x, body_n, colours, body_idx);
      body_draw.draw(GL_TRIANGLES);
    }
    DebugDrawSettings overlay;
    overlay.proxies = show_proxies;
    overlay.springs = show_springs;
    overlay.contacts = show_contacts;
    overlay.regions = show_regions;
    overlay.self_intersections = show_crossings;
    debug.clear();
    garment.debug_draw(debug, overlay);
    if (show_regions) {  // the cloth itself, coloured by region
      triangles_draw.upload(debug.tri_x, debug.tri_n, debug.tri_colour, debug.tri_idx);
      triangles_draw.draw(GL_TRIANGLES);
    } else {
      if (render) (void)render->update(garment);
      const Span<const Vec3> x = render ? render->positions() : garment.positions();
      const Span<const Vec3> n = render ? render->normals() : garment.normals();
      colours.assign(x.size(), Vec3(0.80f, 0.22f, 0.25f));
      cloth_draw.upload({x.begin(), x.end()}, {n.begin(), n.end()}, colours, cloth_idx);
      cloth_draw.draw(GL_TRIANGLES);
    }
    for (std::size_t i = 0; i < layer_draw.size(); ++i) {  // outer garments: blue, then green
      const Garment& layer = outfit.layer(i + 1);
      const Span<const Vec3> x = layer.positions(), n = layer.normals();
      colours.assign(x.size(), i % 2 == 0 ? Vec3(0.22f, 0.42f, 0.80f) : Vec3(0.30f, 0.68f, 0.35f));
      layer_draw[i].upload({x.begin(), x.end()}, {n.begin(), n.end()}, colours, layer_idx[i]);
      layer_draw[i].draw(GL_TRIANGLES);
    }
    if (!debug.line_idx.empty()) {
      glUniform1i(glGetUniformLocation(program, "lit"), 0);
      lines_draw.upload(debug.line_x, std::vector<Vec3>(debug.line_x.size(), Vec3::UnitY()), debug.line_colour, debug.line_idx);
      lines_draw.draw(GL_LINES);
    }

    if (!record.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", frame);
      const std::string path = (std::filesystem::path(record) / name).string();
      if (!save_png(path, fw, fh)) {
        std::fprintf(stderr, "clothsim-viewer: cannot write '%s'\n", path.c_str());
        glfwTerminate();
        return kExitBadInput;
      }
      if (frame >= frames) {
        glfwDestroyWindow(window);
        glfwTerminate();
        return kExitOk;
      }
      continue;
    }
    if (!screenshot.empty()) {
      if (frame >= frames) {
        const bool ok = save_png(screenshot, fw, fh);
        if (!ok) std::fprintf(stderr, "clothsim-viewer: cannot write '%s'\n", screenshot.c_str());
        glfwDestroyWindow(window);
        glfwTerminate();
        return ok ? kExitOk : kExitBadInput;
      }
      continue;
    }

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ImGui::Begin("clothsim");
    ImGui::Text("%s: %zu vertices, %zu loose", scene.name.c_str(), asset.vertex_count(), asset.regions.count(VertexClass::kLoose));
    bool changed = false;
    changed |= ImGui::Combo("integrator", &integrator, integrator_names.data(), static_cast<int>(integrator_names.size()));
    changed |= ImGui::SliderInt("substeps", &settings.substeps, 1, 32);
    changed |= ImGui::SliderInt("iterations", &iterations_slider, 1, 64);
    changed |= ImGui::SliderFloat("stiffness scale", &settings.stiffness_scale, 0.01f, 10.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
    changed |= ImGui::SliderFloat3("wind (m/s)", settings.wind.velocity.data(), -15.0f, 15.0f);
    if (changed) {
      settings.integrator = integrators()[static_cast<std::size_t>(integrator)].integrator;
      set_iterations(settings, iterations_slider);
      for (std::size_t i = 0; i < outfit.size(); ++i) (void)outfit.layer(i).set_settings(settings);
    }
    ImGui::Checkbox("regions", &show_regions);
    ImGui::SameLine();
    ImGui::Checkbox("proxies", &show_proxies);
    ImGui::SameLine();
    ImGui::Checkbox("springs", &show_springs);
    ImGui::SameLine();
    ImGui::Checkbox("contacts", &show_contacts);
    ImGui::SameLine();
    ImGui::Checkbox("crossings", &show_crossings);
    ImGui::Checkbox("pause", &paused);
    const StageTimings& t = garment.timings();
    ImGui::Separator();
    ImGui::Text("step %.1f us: skin %.1f, proxies %.1f, solve %.1f, collide %.1f, normals %.1f", t.total_us, t.skin_us, t.proxies_us,
                t.solve_us, t.collide_us, t.normals_us);
    const StrainStats strain = structural_strain(asset, garment.positions());
    ImGui::Text("strain max %.3f mean %.4f, %llu proxy tests, %u contacts", strain.max, strain.mean,
                static_cast<unsigned long long>(garment.stats().proxy_tests), garment.stats().contacts);
    ImGui::End();
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glfwSwapBuffers(window);
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return kExitOk;
}

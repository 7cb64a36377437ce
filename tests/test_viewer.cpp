// SPDX-License-Identifier: MIT
//
// The viewer renders offscreen under Xvfb (Mesa's software renderer): the screenshot shows the
// character (grey) and the garment (red), framed to fill most of the frame's height whatever the
// character's size; --record writes every frame.
#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/test_support.h"

namespace {

struct Screenshot {
  int width = 0, height = 0;
  int garment = 0, body = 0, outer = 0;  ///< Pixels of each (outer: an outfit's blue garment).
  int top = -1, bottom = -1;  ///< First and last row that is not background.
  double figure_height() const { return top < 0 ? 0 : double(bottom - top + 1) / height; }
};

int run_viewer(const std::string& arguments) {
#ifdef CLOTHSIM_SANITIZED
  // Mesa's GL driver, unloaded before exit, leaks 112 bytes that LeakSanitizer cannot attribute
  // or suppress by module; the library's own leaks are checked by every other test.
  const std::string env = "ASAN_OPTIONS=detect_leaks=0 ";
#else
  const std::string env;
#endif
  const std::string command = env + "xvfb-run -a -s '-screen 0 1280x1024x24' '" + CLOTHSIM_VIEWER + "' " + arguments + " --size 640";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool read_screenshot(const std::filesystem::path& png, Screenshot& out) {
  int channels = 0;
  unsigned char* pixels = stbi_load(png.string().c_str(), &out.width, &out.height, &channels, 3);
  if (pixels == nullptr) return false;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const unsigned char* p = pixels + 3 * (y * out.width + x);
      const int r = p[0], g = p[1], b = p[2];
      if (r > 100 && g < 90 && b < 90) ++out.garment;                                      // the red cloth
      if (b > 100 && b > r + 50 && b > g + 20) ++out.outer;                               // an outfit's blue layer
      if (std::abs(r - g) < 12 && std::abs(g - b) < 16 && r > 40 && r < 170) ++out.body;  // the grey body
      if (std::abs(r - 237) > 24 || std::abs(g - 240) > 24 || std::abs(b - 245) > 24) {  // not the background
        if (out.top < 0) out.top = y;
        out.bottom = y;
      }
    }
  stbi_image_free(pixels);
  return true;
}

Screenshot screenshot(const std::string& arguments, const std::string& name) {
  const std::filesystem::path png = std::filesystem::temp_directory_path() / ("clothsim_viewer_" + name + ".png");
  std::filesystem::remove(png);
  Screenshot shot;
  const int rc = run_viewer(arguments + " --screenshot '" + png.string() + "'");
  EXPECT_EQ(rc, 0) << arguments;
  EXPECT_TRUE(read_screenshot(png, shot)) << png;
  return shot;
}

}  // namespace

TEST(Viewer, ScreenshotUnderXvfbShowsTheCharacterAndTheGarment) {
  const Screenshot shot = screenshot("--frames 30", "default");
  EXPECT_EQ(shot.width, 640);
  EXPECT_EQ(shot.height, 360);
  EXPECT_GT(shot.garment, 1000) << "garment pixels";
  EXPECT_GT(shot.body, 1000) << "body pixels";
  EXPECT_GT(shot.figure_height(), 0.6) << "rows " << shot.top << ".." << shot.bottom;
  EXPECT_LT(shot.figure_height(), 0.99) << "cut off";
}

// A 1.5 m glTF character and a 4.5-unit one are both framed to fill most of the frame's height.
// An outfit: the skirt drawn red, the t-shirt over it blue.
TEST(Viewer, AnOutfitDrawsEveryGarment) {
  const Screenshot one = screenshot("--garment skirt --frames 30", "skirt");
  const Screenshot both = screenshot("--garment skirt --garment tshirt --frames 30", "outfit");
  EXPECT_GT(both.garment, 500) << "skirt pixels";
  EXPECT_EQ(one.outer, 0) << "blue pixels without the t-shirt";
  EXPECT_GT(both.outer, 1000) << "t-shirt pixels";
}

TEST(Viewer, RealCharactersOfAnySizeFillTheFrame) {
  const std::filesystem::path cesium = clothsim::test::data_file("khronos-gltf/CesiumMan/CesiumMan.glb");
  const std::filesystem::path robot = clothsim::test::data_file("raylib/robot.glb");
  if (!std::filesystem::exists(cesium) || !std::filesystem::exists(robot)) GTEST_SKIP() << "needs CLOTHSIM_DATA_DIR";
  for (const auto& [name, args] : {std::pair<std::string, std::string>{"cesium", "--body '" + cesium.string() + "'"},
                                   {"robot", "--body '" + robot.string() + "' --clip Robot_Walking"}}) {
    const Screenshot shot = screenshot(args + " --garment skirt --frames 20", name);
    EXPECT_GT(shot.figure_height(), 0.6) << name << ": rows " << shot.top << ".." << shot.bottom;
    EXPECT_LT(shot.figure_height(), 0.99) << name << ": cut off";
    EXPECT_GT(shot.garment, 500) << name;
  }
}

// The overlays are the library's debug drawing: regions recolour the cloth (tight blue, control
// yellow, loose green) and the proxies add orange lines.
TEST(Viewer, OverlaysDrawThroughTheDebugRenderer) {
  const Screenshot plain = screenshot("--frames 20", "plain");
  const std::filesystem::path png = std::filesystem::temp_directory_path() / "clothsim_viewer_overlays.png";
  ASSERT_EQ(run_viewer("--frames 20 --show regions,proxies --screenshot '" + png.string() + "'"), 0);
  int channels = 0, w = 0, h = 0, blue = 0, green = 0, orange = 0;
  unsigned char* pixels = stbi_load(png.string().c_str(), &w, &h, &channels, 3);
  ASSERT_NE(pixels, nullptr);
  for (int i = 0; i < w * h; ++i) {
    const int r = pixels[3 * i], g = pixels[3 * i + 1], b = pixels[3 * i + 2];
    blue += b > 120 && b > r + 60 && b > g + 30;
    green += g > 100 && g > r + 50 && g > b + 50;
    orange += r > 200 && g > 90 && g < 150 && b < 60;
  }
  stbi_image_free(pixels);
  EXPECT_GT(blue, 50) << "tight (the waistband)";
  EXPECT_GT(green, 200) << "loose";
  EXPECT_GT(orange, 100) << "proxy lines";
  EXPECT_GT(plain.garment, 1000);
}

TEST(Viewer, RecordWritesEveryFrame) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "clothsim_viewer_record";
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_viewer("--frames 3 --record '" + dir.string() + "'"), 0);
  for (const char* frame : {"frame_0001.png", "frame_0002.png", "frame_0003.png"}) {
    Screenshot shot;
    EXPECT_TRUE(read_screenshot(dir / frame, shot)) << frame;
    EXPECT_GT(shot.garment, 1000) << frame;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "frame_0004.png"));
}

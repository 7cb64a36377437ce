// SPDX-License-Identifier: MIT
//
// The viewer renders offscreen under Xvfb (Mesa's software renderer): the screenshot shows the
// character (grey) and the garment (red).
#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

TEST(Viewer, ScreenshotUnderXvfbShowsTheCharacterAndTheGarment) {
  const std::filesystem::path png = std::filesystem::temp_directory_path() / "clothsim_viewer_test.png";
  std::filesystem::remove(png);
#ifdef CLOTHSIM_SANITIZED
  // Mesa's GL driver, unloaded before exit, leaks 112 bytes that LeakSanitizer cannot attribute
  // or suppress by module; the library's own leaks are checked by every other test.
  const std::string env = "ASAN_OPTIONS=detect_leaks=0 ";
#else
  const std::string env;
#endif
  const std::string command = env + std::string("xvfb-run -a -s '-screen 0 1280x1024x24' '") + CLOTHSIM_VIEWER + "' --screenshot '" +
                              png.string() + "' --frames 30 --size 640";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load(png.string().c_str(), &w, &h, &channels, 3);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 360);
  int garment = 0, body = 0;
  for (int i = 0; i < w * h; ++i) {
    const int r = pixels[3 * i], g = pixels[3 * i + 1], b = pixels[3 * i + 2];
    if (r > 100 && g < 90 && b < 90) ++garment;                          // the red cloth
    if (std::abs(r - g) < 12 && std::abs(g - b) < 16 && r > 40 && r < 170) ++body;  // the grey mannequin
  }
  stbi_image_free(pixels);
  EXPECT_GT(garment, 1000) << "garment pixels";
  EXPECT_GT(body, 1000) << "body pixels";
}

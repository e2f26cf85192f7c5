#include "experiments/png_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace experiments {
namespace {

TEST(PngIo, RgbAndGreyRoundTrip) {
  const auto dir = std::filesystem::temp_directory_path() / "moretree_png_test";
  std::filesystem::create_directories(dir);
  std::vector<uint8_t> rgb(7 * 5 * 3), grey(7 * 5);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 37);
  for (size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<uint8_t>(i);
  writePng8((dir / "rgb.png").string(), 7, 5, 3, rgb.data());
  writePng8((dir / "grey.png").string(), 7, 5, 1, grey.data());
  const PngImage a = readPng((dir / "rgb.png").string());
  EXPECT_EQ(a.width, 7);
  EXPECT_EQ(a.height, 5);
  EXPECT_EQ(a.channels, 3);
  EXPECT_EQ(a.pixels, rgb);
  const PngImage b = readPng((dir / "grey.png").string());
  EXPECT_EQ(b.channels, 1);
  EXPECT_EQ(b.pixels, grey);
  // 16-bit samples come back reduced to their high byte.
  std::vector<uint16_t> deep = {0x1234, 0xff00, 0x0001, 0x8000};
  writePng16((dir / "deep.png").string(), 2, 2, deep.data());
  const PngImage c = readPng((dir / "deep.png").string());
  EXPECT_EQ(c.pixels, (std::vector<uint8_t>{0x12, 0xff, 0x00, 0x80}));
}

TEST(PngIo, ErrorsNameTheFile) {
  const auto path = (std::filesystem::temp_directory_path() / "moretree_not_a.png").string();
  std::ofstream(path) << "hello";
  try {
    readPng(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": not a PNG file");
  }
  EXPECT_THROW(readPng("/nonexistent/x.png"), std::runtime_error);
  const uint8_t px = 0;
  EXPECT_THROW(writePng8("/nonexistent/dir/x.png", 1, 1, 1, &px), std::runtime_error);
}

}  // namespace
}  // namespace experiments

#include "nets/rotation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nets {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Rotation, APushPointsToPlusColumnsInItsRotatedFrame) {
  for (double angle : {0.0, 0.3, kPi / 2, 2.0, -2.5, kPi}) {
    const double phi = rotationToColumns(angle);
    const double r0 = 150, c0 = 140, len = 20;
    double ar, ac, br, bc;
    rotatedPixel(r0, c0, 320, phi, ar, ac);
    // Ten... twenty pixels along the push: (d row, d col) = (cos, sin).
    rotatedPixel(r0 + len * std::cos(angle), c0 + len * std::sin(angle), 320, phi, br, bc);
    EXPECT_NEAR(br - ar, 0.0, 1e-9) << angle;
    EXPECT_NEAR(bc - ac, len, 1e-9) << angle;
  }
}

TEST(Rotation, TheImageMovesAsThePixelMathSays) {
  const int n = 64;
  for (double phi : {0.4, 1.3, -2.2}) {
    std::vector<float> img(n * n, 0.0f);
    const int r = 20, c = 41;
    img[r * n + c] = 1.0f;
    const std::vector<float> out = rotateImage(img, n, phi, true);
    double er, ec;
    rotatedPixel(r, c, n, phi, er, ec);
    int br = -1, bc = -1;
    float best = 0;
    for (int i = 0; i < n * n; ++i)
      if (out[i] > best) best = out[i], br = i / n, bc = i % n;
    ASSERT_GT(best, 0.5f);
    EXPECT_LE(std::abs(br - er), 1.0) << phi;
    EXPECT_LE(std::abs(bc - ec), 1.0) << phi;
  }
}

TEST(Rotation, RotatedAndRotatedBackIsUnchangedWithinInterpolationError) {
  const int n = 96;
  std::vector<float> img(n * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double dr = r - n / 2.0, dc = c - n / 2.0;
      img[r * n + c] = std::hypot(dr, dc) < 30 ? static_cast<float>(0.5 + 0.5 * std::sin(r / 7.0) * std::cos(c / 9.0)) : 0.0f;
    }
  for (int a = 0; a < 16; ++a) {
    const double phi = rotationToColumns(2 * kPi * a / 16);
    const std::vector<float> back = rotateImage(rotateImage(img, n, phi, false), n, -phi, false);
    double err = 0;
    int count = 0;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (std::hypot(r - n / 2.0, c - n / 2.0) < 26) err += std::abs(back[r * n + c] - img[r * n + c]), ++count;
    EXPECT_LT(err / count, 0.02) << "orientation " << a;
  }
  // Nearest sampling keeps mask values.
  std::vector<float> mask(n * n, 0.0f);
  for (int i = 0; i < n * n; ++i) mask[i] = static_cast<float>((i / n + i % n) % 3);
  for (float v : rotateImage(mask, n, 0.7, true)) EXPECT_TRUE(v == 0.0f || v == 1.0f || v == 2.0f);
}

}  // namespace
}  // namespace nets

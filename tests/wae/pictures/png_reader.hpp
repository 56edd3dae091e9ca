#pragma once
// read_png(path): a PNG read back as opaque RGB, for the picture tests to look at what was drawn
// ("are there 100 pixels of series 0's colour in the top right quarter?").
//
//   const RgbImage im = read_png("plot.png");
//   EXPECT_GT(im.count_near(wae::series_colour(0), 0.12, 0, 0, im.width / 2, im.height), 100u);

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "wae/pictures/canvas.hpp"

struct RgbImage {
  int width = 0, height = 0;
  std::vector<wae::Rgb> pixels;  // row-major, pixels[y * width + x]

  const wae::Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }

  // The pixels in columns [x0, x1) and rows [y0, y1) (clamped to the image) within `tolerance`
  // of `colour` in every channel.
  std::size_t count_near(wae::Rgb colour, double tolerance, int x0, int y0, int x1, int y1) const {
    std::size_t n = 0;
    for (int y = std::max(0, y0); y < std::min(height, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(width, x1); ++x) {
        const wae::Rgb& p = at(x, y);
        if (std::abs(p.r - colour.r) <= tolerance && std::abs(p.g - colour.g) <= tolerance &&
            std::abs(p.b - colour.b) <= tolerance)
          ++n;
      }
    return n;
  }

  // The pixels there that differ from white by more than 0.02 in some channel: the ink.
  std::size_t count_ink(int x0, int y0, int x1, int y1) const {
    const std::size_t clamped_w = std::max(0, std::min(width, x1) - std::max(0, x0));
    const std::size_t clamped_h = std::max(0, std::min(height, y1) - std::max(0, y0));
    return clamped_w * clamped_h - count_near(wae::Rgb{1, 1, 1}, 0.02, x0, y0, x1, y1);
  }
};

// Reads a PNG (any Cairo can load; an alpha channel is dropped after Cairo premultiplies by it,
// so transparent pixels read as black). Throws std::runtime_error naming the path.
inline RgbImage read_png(const std::string& path) {
  cairo_surface_t* png = cairo_image_surface_create_from_png(path.c_str());
  const cairo_status_t status = cairo_surface_status(png);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(png);
    throw std::runtime_error(fmt::format("{}: cannot read PNG: {}", path, cairo_status_to_string(status)));
  }
  const cairo_format_t format = cairo_image_surface_get_format(png);
  if (format != CAIRO_FORMAT_RGB24 && format != CAIRO_FORMAT_ARGB32) {
    cairo_surface_destroy(png);
    throw std::runtime_error(fmt::format("{}: PNG of a pixel format other than RGB or RGBA", path));
  }
  RgbImage image;
  image.width = cairo_image_surface_get_width(png);
  image.height = cairo_image_surface_get_height(png);
  cairo_surface_flush(png);
  const unsigned char* data = cairo_image_surface_get_data(png);
  const int stride = cairo_image_surface_get_stride(png);
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      // Cairo's pixels are native-endian 32-bit words 0xAARRGGBB (premultiplied alpha in ARGB32).
      std::uint32_t word;
      std::memcpy(&word, data + static_cast<std::size_t>(y) * stride + 4 * x, 4);
      image.pixels[static_cast<std::size_t>(y) * image.width + x] =
          wae::Rgb{((word >> 16) & 0xff) / 255.0, ((word >> 8) & 0xff) / 255.0, (word & 0xff) / 255.0};
    }
  cairo_surface_destroy(png);
  return image;
}

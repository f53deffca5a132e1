// RGBA images for the preview renderer: PNG writing, image file decoding for textures, and
// bitmap text for labels. The codecs (stb_image, stb_image_write, stb_easy_font) stay inside
// image.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "iface/base/result.h"

namespace iface {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  bool operator==(const Rgba&) const = default;
};

// 8 bits per channel, rows top to bottom, 4 bytes per pixel (R, G, B, A), not premultiplied.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;

  Image() = default;
  Image(int w, int h, Rgba fill = {});

  bool empty() const { return width <= 0 || height <= 0; }
  Rgba at(int x, int y) const;  // precondition: inside
  void set(int x, int y, Rgba c);
  void fill(Rgba c);
  // Fills the rectangle [x0, x1) x [y0, y1), clipped to the image; blends by c.a.
  void fillRect(int x0, int y0, int x1, int y1, Rgba c);
  // Copies `src` with its top-left corner at (x, y), clipped to this image.
  void blit(const Image& src, int x, int y);

  // PNG bytes (deterministic for the same pixels).
  std::string encodePng() const;
  // Writes a PNG file.
  Result<void> savePng(const std::string& path) const;
};

// A decoded image file (PNG, JPEG, GIF's first frame, BMP, ...) with the number of channels it
// stores: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA. Pixels are expanded to RGBA.
struct DecodedImage {
  Image image;
  int components = 4;
};
Result<DecodedImage> decodeImage(std::string_view bytes);
// Cap on an image file's size: texture files are small; 256 MiB is far above any image a face
// would carry. Unit: bytes.
inline constexpr std::size_t kMaxImageFileBytes = std::size_t{256} << 20;

Result<DecodedImage> loadImageFile(const std::string& path);

// Bitmap text (stb_easy_font's glyphs: about 7 pixels tall at scale 1, drawn at integer scales).
// (x, y) is the top-left corner of the first line; '\n' starts a new line.
void drawText(Image& img, int x, int y, std::string_view text, Rgba color, int scale = 1);
// Size in pixels of the text as drawText draws it.
int textWidth(std::string_view text, int scale = 1);
int textHeight(std::string_view text, int scale = 1);

}  // namespace iface

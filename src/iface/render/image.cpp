// Images: the one translation unit of the renderer that compiles the stb codecs. They are compiled
// as static functions (STB_IMAGE_STATIC, STB_IMAGE_WRITE_STATIC; stb_easy_font is static by
// itself), so this copy can neither clash with the one inside the tinygltf target nor with the one
// Debian's libdraco.so exports (docs/building.md).
#include "iface/render/image.h"

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "iface/base/file_io.h"

namespace {

// PNG's deflate stream through zlib (level 6) instead of stb's own compressor, which is several
// times slower for larger output (a contact sheet spent a sixth of its time there). stb frees
// the result with free().
unsigned char* zlibCompress(unsigned char* data, int data_len, int* out_len, int /*quality*/) {
  uLongf bound = compressBound(static_cast<uLong>(data_len));
  auto* out = static_cast<unsigned char*>(std::malloc(bound));
  if (!out) return nullptr;
  if (compress2(out, &bound, data, static_cast<uLong>(data_len), 6) != Z_OK) {
    std::free(out);
    return nullptr;
  }
  *out_len = static_cast<int>(bound);
  return out;
}

}  // namespace

#define STBIW_ZLIB_COMPRESS zlibCompress
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_NO_STDIO
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include <stb_easy_font.h>
#include <stb_image.h>
#include <stb_image_write.h>

namespace iface {

Image::Image(int w, int h, Rgba c) : width(std::max(0, w)), height(std::max(0, h)) {
  rgba.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
  fill(c);
}

Rgba Image::at(int x, int y) const {
  std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 4;
  return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

void Image::set(int x, int y, Rgba c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 4;
  rgba[i] = c.r;
  rgba[i + 1] = c.g;
  rgba[i + 2] = c.b;
  rgba[i + 3] = c.a;
}

void Image::fill(Rgba c) {
  for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
    rgba[i] = c.r;
    rgba[i + 1] = c.g;
    rgba[i + 2] = c.b;
    rgba[i + 3] = c.a;
  }
}

void Image::fillRect(int x0, int y0, int x1, int y1, Rgba c) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width);
  y1 = std::min(y1, height);
  const int a = c.a;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      if (a == 255) {
        set(x, y, c);
        continue;
      }
      // "Over" with integer rounding: out = (src * a + dst * (255 - a)) / 255.
      Rgba d = at(x, y);
      auto mix = [a](int s, int t) { return static_cast<std::uint8_t>((s * a + t * (255 - a) + 127) / 255); };
      set(x, y, {mix(c.r, d.r), mix(c.g, d.g), mix(c.b, d.b), static_cast<std::uint8_t>(std::max<int>(d.a, a))});
    }
}

void Image::blit(const Image& src, int x, int y) {
  for (int j = 0; j < src.height; ++j) {
    int ty = y + j;
    if (ty < 0 || ty >= height) continue;
    for (int i = 0; i < src.width; ++i) {
      int tx = x + i;
      if (tx < 0 || tx >= width) continue;
      set(tx, ty, src.at(i, j));
    }
  }
}

namespace {

void appendBytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
}

}  // namespace

std::string Image::encodePng() const {
  std::string out;
  if (empty()) return out;
  stbi_write_png_to_func(appendBytes, &out, width, height, 4, rgba.data(), width * 4);
  return out;
}

Result<void> Image::savePng(const std::string& path) const {
  if (empty()) return Result<void>::failure("cannot write an empty image to " + path);
  std::string bytes = encodePng();
  if (bytes.empty()) return Result<void>::failure("could not encode " + path + " as PNG");
  return writeFile(path, bytes);
}

Result<DecodedImage> decodeImage(std::string_view bytes) {
  if (bytes.size() > static_cast<std::size_t>(1) << 30) return Result<DecodedImage>::failure("image larger than 1 GiB");
  int w = 0, h = 0, comp = 0;
  stbi_uc* px = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()),
                                      &w, &h, &comp, 4);
  if (!px) {
    const char* why = stbi_failure_reason();
    return Result<DecodedImage>::failure(std::string("cannot decode image: ") + (why ? why : "unknown format"));
  }
  DecodedImage d;
  d.image.width = w;
  d.image.height = h;
  d.image.rgba.assign(px, px + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  d.components = comp;
  stbi_image_free(px);
  return d;
}

Result<DecodedImage> loadImageFile(const std::string& path) {
  auto bytes = readFile(path, kMaxImageFileBytes);
  if (!bytes) return Result<DecodedImage>::failure(bytes.error());
  auto d = decodeImage(*bytes);
  if (!d) return Result<DecodedImage>::failure(path + ": " + d.error());
  return d;
}

namespace {

// stb_easy_font's vertex: x, y, z as floats and an RGBA colour (16 bytes).
struct EasyFontVertex {
  float x, y, z;
  unsigned char color[4];
};

// stb_easy_font has glyphs for printable ASCII only and indexes its tables with the byte: any
// other byte would read outside them. Each other character (a UTF-8 sequence counts as one, its
// continuation bytes are dropped) is drawn as '?'; line ends are kept.
std::string fontText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    auto c = static_cast<unsigned char>(ch);
    if ((c >= 32 && c <= 126) || c == '\n') out += ch;
    else if (c < 0x80 || c >= 0xC0) out += '?';  // not a UTF-8 continuation byte
  }
  return out;
}

}  // namespace

void drawText(Image& img, int x, int y, std::string_view text, Rgba color, int scale) {
  if (text.empty()) return;
  scale = std::max(1, scale);
  std::string buf = fontText(text);  // stb_easy_font takes a mutable char*
  // About 270 bytes per character (stb_easy_font's estimate); leave room for twice that.
  std::vector<EasyFontVertex> verts(buf.size() * 40 + 64);
  int quads = stb_easy_font_print(0, 0, buf.data(), nullptr, verts.data(),
                                  static_cast<int>(verts.size() * sizeof(EasyFontVertex)));
  for (int q = 0; q < quads; ++q) {
    const EasyFontVertex* v = &verts[static_cast<std::size_t>(q) * 4];
    float x0 = v[0].x, x1 = v[0].x, y0 = v[0].y, y1 = v[0].y;
    for (int k = 1; k < 4; ++k) {
      x0 = std::min(x0, v[k].x);
      x1 = std::max(x1, v[k].x);
      y0 = std::min(y0, v[k].y);
      y1 = std::max(y1, v[k].y);
    }
    // The glyph quads sit on whole font units; round to whole pixels at the chosen scale.
    auto px = [scale](float f) { return static_cast<int>(f * static_cast<float>(scale) + 0.5f); };
    img.fillRect(x + px(x0), y + px(y0), x + px(x1), y + px(y1), color);
  }
}

int textWidth(std::string_view text, int scale) {
  std::string buf = fontText(text);
  return stb_easy_font_width(buf.data()) * std::max(1, scale);
}

int textHeight(std::string_view text, int scale) {
  std::string buf = fontText(text);
  return stb_easy_font_height(buf.data()) * std::max(1, scale);
}

}  // namespace iface

// iface sheet RIG -o OUT.png: a contact sheet, the canonical face and one tile per expression.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/render_common.h"
#include "iface/base/resolver.h"
#include "iface/render/render.h"
#include "iface/rig/rig.h"

namespace iface::cli {

namespace {

// Layout of the sheet. Units: pixels.
constexpr int kGap = 6;       // between tiles and around the sheet
constexpr int kLabelPad = 4;  // above and below a label's text
constexpr Rgba kSheetColor{34, 35, 38, 255};
constexpr Rgba kLabelStrip{20, 20, 22, 255};
constexpr Rgba kLabelText{235, 235, 235, 255};

std::string weightText(double w) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", w);
  return buf;
}

}  // namespace

int runSheet(int argc, char** argv) {
  std::vector<OptionSpec> opts = {
      {"--output", "-o", true, false, "OUT.png", "the PNG to write (required)"},
      {"--size", "", true, false, "TILE_WxH", "size of one tile in pixels (default 256x256)"},
      {"--columns", "", true, false, "N", "tiles per row (default: about square)"},
      {"--weight", "", true, false, "W", "the weight each expression is shown at (default 1)"},
  };
  for (OptionSpec& o : pictureOptions()) opts.push_back(o);
  Args args("sheet", "RIG -o OUT.png [--size TILE_WxH] [--columns N] [--weight W]",
            "Draws a contact sheet of a face rig: a first tile with the canonical face, then one tile\n"
            "per expression at weight 1 (or W), in the rig's order, each labelled with its name.\n"
            "Every tile is seen from the same camera, framed on all the tiles' poses together, so\n"
            "expressions compare at a glance. Progress is shown on stderr when it is a terminal.\n"
            "Exit status: 0 when the sheet was written, 1 on an input or output error, 2 on a usage\n"
            "error.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() != 1) return args.usageError("expected one RIG");
  if (!args.has("--output")) return args.usageError("no output: give -o OUT.png");
  RenderOptions ro;
  ro.width = ro.height = 256;
  if (args.has("--size") && !parseImageSize(args.get("--size"), ro.width, ro.height))
    return args.usageError("--size needs TILE_WxH with both sides from 1 to " + std::to_string(kMaxPictureSide));
  if (!pictureOptionsFrom(args, ro)) return kExitUsage;
  double weight = 1;
  if (args.has("--weight")) {
    auto w = parseNumber(args.get("--weight"));
    if (!w || !std::isfinite(*w)) return args.usageError("--weight needs a number");
    weight = *w;
  }
  long long columns = 0;
  if (args.has("--columns")) {
    auto c = parseCount(args.get("--columns"));
    if (!c || *c < 1 || *c > 1000) return args.usageError("--columns needs a whole number from 1 to 1000");
    columns = *c;
  }

  const std::string& input = args.positionals()[0];
  if (!looksLikeRig(input)) {
    std::fprintf(stderr,
                 "iface sheet: error: %s is not a rig (no \"IFRIG\" magic bytes); make one with 'iface extract'\n",
                 input.c_str());
    return kExitError;
  }
  DiagnosticSink sink;
  auto rig = FaceRig::load(input, sink);
  printDiagnostics(sink);
  if (!rig) return kExitError;

  const auto& names = rig->expressionNames();
  const std::size_t tiles = names.size() + 1;
  if (columns == 0) columns = static_cast<long long>(std::ceil(std::sqrt(static_cast<double>(tiles))));
  const auto cols = static_cast<std::size_t>(std::min<long long>(columns, static_cast<long long>(tiles)));
  const std::size_t rows = (tiles + cols - 1) / cols;

  // Labels: twice the font's size when the tile has room for it.
  const int scale = ro.width >= 200 ? 2 : 1;
  const int label_h = textHeight("Ag", scale) + 2 * kLabelPad;
  const long long sheet_w = static_cast<long long>(cols) * (ro.width + kGap) + kGap;
  const long long sheet_h = static_cast<long long>(rows) * (ro.height + label_h + kGap) + kGap;
  // A sheet larger than 16384 pixels a side is not a preview any more.
  constexpr long long kMaxSheetSide = 16384;  // pixels
  if (sheet_w > kMaxSheetSide || sheet_h > kMaxSheetSide)
    return args.usageError("the sheet would be " + std::to_string(sheet_w) + "x" + std::to_string(sheet_h) +
                           " pixels; use smaller tiles or other --columns");

  // Every tile's pose, and one camera for all of them, framed on them all.
  std::vector<std::unique_ptr<Scene>> posed;
  {
    std::vector<float> w(names.size(), 0.0f);
    for (std::size_t t = 0; t < tiles; ++t) {
      std::fill(w.begin(), w.end(), 0.0f);
      if (t > 0) w[t - 1] = static_cast<float>(weight);
      posed.push_back(rig->poseScene(w));
    }
  }
  if (ro.view != View::kViewpoint) {
    DiagnosticSink quiet;
    Bounds box;
    for (const auto& s : posed) {
      Bounds b = sceneBounds(*s, quiet);
      if (!b.valid) continue;
      box.add(b.lo);
      box.add(b.hi);
    }
    ro.camera = frameCamera(box, ro.view, static_cast<float>(ro.width) / static_cast<float>(ro.height),
                            ro.field_of_view, ro.frame_margin);
  }
  std::string dir = std::filesystem::path(input).parent_path().string();
  ro.base_dir = dir.empty() ? "." : dir;
  // Every tile shows the same textures: decode them once for the sheet.
  ro.textures = std::make_shared<TextureCache>(ro.resolver ? ro.resolver : defaultFileResolver(), ro.base_dir);

  Image sheet(static_cast<int>(sheet_w), static_cast<int>(sheet_h), kSheetColor);
  DiagnosticSink rsink;
  {
    Progress progress("sheet", "tile", tiles);
    for (std::size_t t = 0; t < tiles; ++t) {
      std::string label = t == 0 ? "canonical" : names[t - 1];
      progress.step(t + 1, label);
      // Diagnostics repeat tile after tile (the same face); keep the first tile's.
      DiagnosticSink tile_sink;
      Image tile = renderScene(*posed[t], ro, tile_sink);
      if (t == 0) rsink.append(tile_sink);
      const int x = kGap + static_cast<int>(t % cols) * (ro.width + kGap);
      const int y = kGap + static_cast<int>(t / cols) * (ro.height + label_h + kGap);
      sheet.blit(tile, x, y);
      if (t > 0 && weight != 1) label += " " + weightText(weight);
      sheet.fillRect(x, y + ro.height, x + ro.width, y + ro.height + label_h, kLabelStrip);
      // Long names are cut to the tile's width.
      while (label.size() > 1 && textWidth(label, scale) > ro.width - 2 * kLabelPad) label.pop_back();
      const int tx = x + std::max(kLabelPad, (ro.width - textWidth(label, scale)) / 2);
      drawText(sheet, tx, y + ro.height + kLabelPad, label, kLabelText, scale);
    }
  }
  printDiagnostics(rsink);
  if (Result<void> saved = sheet.savePng(args.get("--output")); !saved) {
    std::fprintf(stderr, "iface sheet: error: %s\n", saved.error().c_str());
    return kExitError;
  }
  return kExitOk;
}

}  // namespace iface::cli

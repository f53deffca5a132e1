// Pieces shared by the picture verbs (render, sheet); defined in cmd_render.cpp.
#pragma once

#include <string>
#include <vector>

#include "cli/args.h"
#include "iface/render/render.h"

namespace iface::cli {

// Largest picture side the verbs accept. Unit: pixels.
inline constexpr int kMaxPictureSide = 4096;

// "WxH" (also "W" for a square) with both sides in 1..kMaxPictureSide.
bool parseImageSize(const std::string& text, int& width, int& height);

// True when the file is a rig: it starts with the rig magic "IFRIG" (docs/rig-format.md), or it
// cannot be read and its name ends in ".rig".
bool looksLikeRig(const std::string& path);

// The options both verbs take for the picture: --view, --shading, --samples, --background,
// --transparent.
std::vector<OptionSpec> pictureOptions();
// Fills RenderOptions from them; false after a usage message.
bool pictureOptionsFrom(const Args& args, RenderOptions& out);

}  // namespace iface::cli

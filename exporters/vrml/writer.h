// The canonical VRML97 pretty printer. Writing is lossless for everything the parser keeps
// (parse -> write -> parse gives an equal scene) and idempotent (write(parse(write(x))) is
// byte-identical to write(x)). See docs/vrml-writer.md for the layout rules.
#pragma once

#include <string>

#include "iface/scene/node.h"

namespace iface {

struct WriteOptions {
  bool comments = true;      // write kept comments back
  int indent = 2;            // spaces per level
  int line_width = 100;      // short MF values stay on one line up to this width. Unit: characters
};

std::string writeVrml(const Scene& scene, const WriteOptions& opts = {});

}  // namespace iface

// Shared by the verbs that write glTF (convert, bake): output options and the report.
#pragma once

#include <string>
#include <vector>

#include "cli/args.h"
#include "exporters/gltf/gltf.h"

namespace iface::cli {

std::vector<OptionSpec> gltfOutputOptions();
// From -o (the extension picks .glb or .gltf), --draco, --meshopt. False after a usage message.
bool gltfOptionsFrom(const Args& args, GltfOptions& o);
void printGltfReport(const GltfReport& r, const std::string& out, const std::string& verb);

}  // namespace iface::cli

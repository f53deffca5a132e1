// iface: the InterFace command-line tool. One verb per file (cmd_*.cpp).
#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "cli/args.h"
#include "cli/commands.h"
#include "iface/base/version.h"

namespace {

struct Verb {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

const Verb kVerbs[] = {
    {"check", iface::cli::runCheck, "validate VRML97 files (errors as FILE:LINE:COL)"},
    {"fmt", iface::cli::runFmt, "write the canonical VRML97 text of a file"},
    {"info", iface::cli::runInfo, "count nodes, DEF/USE, PROTOs, ROUTEs, points and faces"},
    {"extract", iface::cli::runExtract, "build a face rig from a canonical face and expression faces"},
    {"rig", iface::cli::runRig, "describe a rig (rig info RIG --json)"},
    {"refine", iface::cli::runRefine, "subdivide a rig's face (Loop or Catmull-Clark), expressions carried through"},
    {"pose", iface::cli::runPose, "write the face in one pose (weights per expression)"},
    {"import-tri", iface::cli::runImportTri, "FaceGen TRI head to a canonical face and one file per morph"},
    {"weights", iface::cli::runWeights, "the composited weight timeline of a scene script (CSV or JSON)"},
#if IFACE_HAVE_GLTF
    {"convert", iface::cli::runConvert, "a VRML97 scene as glTF 2.0 (.glb or .gltf)"},
#endif
    {"bake", iface::cli::runBake, "bake a rig's animation: glTF morph targets, or VRML97 interpolators"},
    {"lipsync", iface::cli::runLipsync, "speech to a lips action: a recording, a transcript, or cue files (Rhubarb)"},
    {"live", iface::cli::runLive, "drive the face from commands on stdin; one JSON line of weights per frame"},
    {"render", iface::cli::runRender, "draw a preview PNG of a VRML file or a posed rig"},
    {"sheet", iface::cli::runSheet, "a contact sheet PNG: the canonical face and every expression"},
#if IFACE_HAVE_STUDIO
    {"studio", iface::cli::runStudio, "a web page that animates the face live (modeler, layers, script; --serve)"},
#endif
};

void printUsage(std::FILE* f) {
  std::fprintf(f,
               "usage: iface VERB [OPTIONS] ...\n\n"
               "InterFace: real-time facial animation on VRML97.\n\nverbs:\n");
  for (const Verb& v : kVerbs) std::fprintf(f, "  %-12s %s\n", v.name, v.summary);
  std::fprintf(f, "\n'iface VERB --help' describes one verb.\n");
}

}  // namespace

int main(int argc, char** argv) {
  // A batch tool allocates and frees arrays in quick succession: freed memory stays in the heap
  // (up to 64 MiB) rather than going back to the system at once, so reusing it costs no page
  // faults. Blocks of 1 MiB and more come from memory.cpp (huge pages). Units: bytes.
  mallopt(M_TRIM_THRESHOLD, 64 * 1024 * 1024);
  mallopt(M_TOP_PAD, 4 * 1024 * 1024);
  if (argc < 2) {
    printUsage(stderr);
    return iface::cli::kExitUsage;
  }
  std::string verb = argv[1];
  if (verb == "--help" || verb == "-h" || verb == "help") {
    printUsage(stdout);
    return iface::cli::kExitOk;
  }
  if (verb == "--version") {
    std::printf("iface %s\n", iface::kVersionString);
    return iface::cli::kExitOk;
  }
  for (const Verb& v : kVerbs)
    if (verb == v.name) return v.run(argc - 2, argv + 2);
  std::fprintf(stderr, "iface: unknown verb '%s'\n\n", verb.c_str());
  printUsage(stderr);
  return iface::cli::kExitUsage;
}

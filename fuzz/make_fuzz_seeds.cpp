// Writes the generated seed inputs of the fuzz targets into DIR/<grammar>/ (scripts/fuzz runs it):
// a small rig extracted from a two-pose face (with a colour delta), a rig of a strip the VRML bake
// splits, a small TRI head with one morph of each kind, and the sample animation files. Seeds only steer the fuzzer; no test compares against them.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz/fuzz_common.h"
#include "iface/rig/rig.h"
#include "parsers/vrml97/parser.h"

namespace {

void put(const std::filesystem::path& p, const std::string& bytes) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

template <class T>
void raw(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

std::string face(float lift, float turn) {
  return "#VRML V2.0 utf8\n"
         "DEF Head Transform { rotation 0 1 0 " + std::to_string(turn) + " children [\n"
         "  DEF Skin Shape { appearance Appearance { material DEF SkinMat Material { diffuseColor 0.8 0.6 0.5 } }\n"
         "    geometry IndexedFaceSet { coord DEF SkinCoord Coordinate { point [ 0 0 0, 1 0 0, 1 1 " +
         std::to_string(lift) + ", 0 1 0 ] }\n"
         // The lift also reddens one vertex: a colour delta, so the seed has a COLR section.
         "      color DEF SkinColors Color { color [ 0.5 0.5 0.5, 0.5 0.5 0.5, " + (lift > 0 ? "0.8 0.4 0.4" : "0.5 0.5 0.5") +
         ", 0.5 0.5 0.5 ] }\n      coordIndex [ 0 1 2 -1 0 2 3 -1 ] } } ] }\n";
}

// A strip of 12 quads along x with per-point colours and texture coordinates; `lift` raises its
// first two bottom points: a mesh the plain VRML bake splits into parts (docs/vrml-bake.md).
std::string strip(float lift) {
  std::string pts, cols, uvs, idx;
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i <= 12; ++i) {
      pts += std::to_string(i) + " " + std::to_string(row) + " " + std::to_string(row == 0 && i < 2 ? lift : 0.0f) + ", ";
      cols += row == 0 && i < 2 && lift > 0 ? "0.9 0.3 0.3, " : "0.5 0.5 0.5, ";
      uvs += std::to_string(i / 12.0) + " " + std::to_string(row) + ", ";
    }
  for (int i = 0; i < 12; ++i)
    idx += std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 14) + " " + std::to_string(i + 13) + " -1 ";
  return "#VRML V2.0 utf8\nDEF Strip Shape { appearance Appearance { material Material { } } geometry IndexedFaceSet {\n"
         "  coord DEF StripCoord Coordinate { point [ " + pts + "] }\n  color DEF StripColors Color { color [ " + cols +
         "] }\n  texCoord TextureCoordinate { point [ " + uvs + "] }\n  coordIndex [ " + idx + "] creaseAngle 1 } }\n";
}

// FRTRI003 (docs/facegen-tri.md): 4 vertices, 1 triangle, 1 quad, uvs, one difference morph and
// one stat morph of one vertex.
std::string tri() {
  std::string s = "FRTRI003";
  for (std::int32_t v : {4, 1, 1, 0, 0, 4, 1, 1, 1, 1}) raw(s, v);  // V T Q LV LS X ext Md Ms K
  s.append(16, '\0');
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f}) raw(s, f);
  for (float f : {0.5f, 0.5f, 0.2f}) raw(s, f);                   // the stat block
  for (std::int32_t v : {0, 1, 2}) raw(s, v);                     // triangle
  for (std::int32_t v : {0, 1, 2, 3}) raw(s, v);                  // quad
  for (float f : {0.f, 0.f, 1.f, 0.f, 1.f, 1.f, 0.f, 1.f}) raw(s, f);  // uvs
  for (std::int32_t v : {0, 1, 2}) raw(s, v);
  for (std::int32_t v : {0, 1, 2, 3}) raw(s, v);
  raw(s, std::int32_t{6});
  s.append("Smile", 6);
  raw(s, 0.001f);
  for (int v = 0; v < 4; ++v)
    for (std::int16_t d : {std::int16_t(v * 10), std::int16_t(0), std::int16_t(-5)}) raw(s, d);
  raw(s, std::int32_t{6});
  s.append("Blink", 6);
  raw(s, std::int32_t{1});
  raw(s, std::int32_t{2});
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds DIR\n");
    return 2;
  }
  std::filesystem::path dir = argv[1];
  using namespace iface;
  // The rig.
  ParseOptions po;
  DiagnosticSink sink;
  auto canonical = parseVrml(face(0, 0), "canonical.wrl", po, sink);
  auto lifted = parseVrml(face(0.5f, 0), "lift.wrl", po, sink);
  auto turned = parseVrml(face(0, 0.3f), "turn.wrl", po, sink);
  auto rig = FaceRig::extract(*canonical, {"lift", "turn"}, {lifted.get(), turned.get()}, {}, sink);
  if (!rig) {
    for (const auto& d : sink.diagnostics()) std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
    return 1;
  }
  put(dir / "rig" / "small.rig", rig->toBytes());
  auto flat = parseVrml(strip(0), "strip.wrl", po, sink);
  auto raised = parseVrml(strip(0.7f), "raise.wrl", po, sink);
  auto strip_rig = FaceRig::extract(*flat, {"raise"}, {raised.get()}, {}, sink);
  if (!strip_rig) {
    for (const auto& d : sink.diagnostics()) std::fprintf(stderr, "%s\n", formatDiagnostic(d).c_str());
    return 1;
  }
  put(dir / "rig" / "strip.rig", strip_rig->toBytes());
  put(dir / "tri" / "small.tri", tri());
  put(dir / "vrml" / "face.wrl", face(0.25f, 0.1f));
  put(dir / "vrml" / "geometry.wrl",
      "#VRML V2.0 utf8\nPROTO P [ field SFFloat r 1 exposedField SFColor c 1 0 0 ] {\n"
      " Shape { appearance Appearance { material Material { diffuseColor IS c } } geometry Sphere { radius IS r } } }\n"
      "DEF A Transform { scale 2 1 1 children [ P { r 0.5 } USE A ] }\n"
      "Shape { geometry ElevationGrid { xDimension 3 zDimension 2 height [ 0 1 0 1 0 1 ] } }\n"
      "Shape { geometry Extrusion { spine [ 0 0 0, 0 1 0, 1 2 0 ] crossSection [ 0 0, 1 0, 1 1, 0 0 ] } }\n"
      "Shape { geometry Box {} } Shape { geometry Cone {} } Shape { geometry Cylinder {} }\n"
      "Shape { appearance Appearance { texture ImageTexture { url \"t.png\" } } geometry Text { string \"x\" } }\n"
      "DEF T TimeSensor { loop TRUE } DEF I PositionInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 1 1 1 ] }\n"
      "ROUTE T.fraction_changed TO I.set_fraction ROUTE I.value_changed TO A.set_translation\n"
      "EXTERNPROTO E [ field SFFloat r ] \"e.wrl#E\" Shape { geometry E {} }\n");
  // A mesh played at a pace (TimeSensor -> ScalarInterpolator -> CoordinateInterpolator and
  // NormalInterpolator), as the plain VRML bake writes it (docs/vrml-bake.md, "Paced keys").
  put(dir / "vrml" / "paced.wrl",
      "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
      " normal DEF N Normal { vector [ 0 0 1 ] } normalIndex [ 0 0 0 -1 ] coordIndex [ 0 1 2 -1 ] } }\n"
      "DEF Clock TimeSensor { cycleInterval 3 loop TRUE }\n"
      "DEF Pace ScalarInterpolator { key [ 0 .5 1 ] keyValue [ 0 .25 1 ] }\n"
      "DEF Move CoordinateInterpolator { key [ 0 .5 1 ] keyValue [ 0 0 0, 1 0 0, 0 1 0, 0 0 1, 1 0 0, 0 1 0, 0 0 0, 2 0 0, 0 1 0 ] }\n"
      "DEF Turn NormalInterpolator { key [ 0 1 ] keyValue [ 0 0 1, 0 1 0 ] }\n"
      "ROUTE Clock.fraction_changed TO Pace.set_fraction ROUTE Pace.value_changed TO Move.set_fraction\n"
      "ROUTE Pace.value_changed TO Turn.set_fraction ROUTE Move.value_changed TO C.set_point\n"
      "ROUTE Turn.value_changed TO N.set_vector\n");
  for (const char* f : {"emotions.act", "eyes.act", "head.act", "lips.act", "nonintentional.act", "sneeze.act"})
    put(dir / "actions" / f, fuzz::readSample(std::string("anim/") + f));
  put(dir / "expressions" / "expressions.set", fuzz::readSample("anim/expressions.set"));
  put(dir / "script" / "demo.script", fuzz::readSample("anim/demo.script"));
  put(dir / "script" / "live.txt",
      "group g alpha 0.5\nat 0 start Smile in g\nat +1 stop Smile\nat now alpha g 0.2 over 1\n"
      "start Sneeze in g speed 2\nseed 3\ninclude other.script\nend 4\n");
  return 0;
}

// A small software rasterizer for previews of VRML97 scenes (a face, a pose): the scene is
// expanded (PROTO instances), flattened (world matrices) and triangulated with the geometry module,
// then drawn with a z-buffer, a perspective camera and the VRML97 lighting model (clause 4.14):
// Material diffuse, specular, emissive, shininess and transparency, Color nodes, ImageTexture and
// PixelTexture with TextureTransform, solid (back faces culled) and two-sided geometry. Edges are
// smoothed by supersampling. The output depends only on the scene and the options (no threads, no
// clocks), so the same input gives the same pixels.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "iface/base/diagnostics.h"
#include "iface/base/math.h"
#include "iface/base/resolver.h"
#include "iface/geom/flatten.h"
#include "iface/render/image.h"
#include "iface/render/texture.h"
#include "iface/scene/node.h"

namespace iface {

// Where the camera stands. The fitted views look at the centre of the scene's bounding box from
// far enough away that the whole box is in the picture.
enum class View {
  kFront,         // on +Z looking down -Z, +Y up (the VRML default Viewpoint's direction)
  kLeft,          // on -X (the viewer's left) looking down +X
  kRight,         // on +X looking down -X
  kTop,           // on +Y looking down -Y, -Z up in the picture
  kThreeQuarter,  // front view turned 35 degrees about +Y toward +X and raised 15 degrees
  kViewpoint,     // the scene's first Viewpoint as written (not fitted)
};
std::optional<View> viewFromName(std::string_view name);  // "front", "left", ..., "viewpoint"
std::string_view viewName(View v);

// A perspective camera, in the terms of the Viewpoint node (clause 6.53): it looks down its local
// -Z with +Y up; `orientation` turns that into the world.
struct Camera {
  Vec3 position{0, 0, 10};
  Quat orientation;
  float field_of_view = 0.785398f;  // radians: the smaller of the picture's two angles (clause 6.53)
  float near_distance = 0.01f;      // world units: nearer geometry is clipped away
};

// An axis-aligned box in world units.
struct Bounds {
  Vec3 lo, hi;
  bool valid = false;
  void add(const Vec3& p);
  Vec3 center() const { return (lo + hi) * 0.5f; }
  float diagonal() const { return valid ? length(hi - lo) : 0.0f; }
};

enum class Shading {
  kPerPixel,  // normals interpolated and lit at every sample (Phong shading)
  kGouraud,   // lit at the vertices, colours interpolated
};

// Default cap on the memory of a drawn scene's meshes once expanded. Unit: bytes (2 GiB).
inline constexpr std::size_t kDefaultMaxPreparedBytes = std::size_t{2} << 30;

struct RenderOptions {
  int width = 512;   // pixels
  int height = 512;  // pixels
  View view = View::kFront;
  // When set, used as it is instead of the view (a contact sheet frames every tile the same way).
  std::optional<Camera> camera;
  Shading shading = Shading::kPerPixel;
  // Samples per pixel along each axis (3 = 9 samples per pixel), averaged for smooth edges.
  int supersample = 3;
  // The fitted views leave this fraction of free space: the bounding box spans 1/frame_margin of
  // the picture's smaller side. Unit: ratio (1.1 = 10% margin).
  float frame_margin = 1.12f;
  float field_of_view = 0.785398f;  // radians, for the fitted views (45 degrees)
  // Background colour; when unset, the scene's first Background skyColor, else a neutral grey.
  std::optional<Vec3> background;
  bool transparent_background = false;  // alpha = coverage instead of an opaque background
  // Where texture files come from (confinement and caps are the resolver's); null: a FileResolver
  // with no root. Relative urls resolve against the file each url is written in.
  std::shared_ptr<Resolver> resolver;
  // Directory for the relative texture urls of nodes made in memory (no file); when empty, the
  // directory of the scene's file (Scene::file).
  std::string base_dir;
  // When set, textures come from this cache (and stay decoded in it for the next render): a
  // contact sheet decodes each image once instead of once per tile.
  std::shared_ptr<TextureCache> textures;
  // Caps on the expanded scene (every USE followed, each a copy): node visits, and the bytes of the
  // world-space meshes. Exceeding one is an error (nothing drawn). Units: nodes; bytes.
  std::size_t max_expanded_nodes = kDefaultMaxExpandedNodes;
  std::size_t max_memory_bytes = kDefaultMaxPreparedBytes;
  // Called with the fraction done (0..1) while drawing; may be empty.
  std::function<void(double)> progress;
};

// The world-space bounding box of everything the scene draws (expanded and flattened).
Bounds sceneBounds(const Scene& scene, DiagnosticSink& sink);

// The camera of a fitted view for a box, at an aspect ratio (width / height).
Camera frameCamera(const Bounds& box, View view, float aspect, float field_of_view = 0.785398f, float margin = 1.12f);

// The camera RenderOptions would use for this scene (the scene's first Viewpoint for kViewpoint,
// or the default Viewpoint of clause 6.53 with a warning when there is none).
Camera cameraFor(const Scene& scene, const RenderOptions& opts, DiagnosticSink& sink);

// Draws the scene. Problems (a texture that cannot be read, geometry that cannot be drawn) are
// warnings in the sink; the picture is drawn without them.
Image renderScene(const Scene& scene, const RenderOptions& opts, DiagnosticSink& sink);

}  // namespace iface

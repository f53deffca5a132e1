// The preview rasterizer. Every expected pixel is worked out by hand from the camera and the
// VRML97 lighting equations (clause 4.14.4) in the comments.
#include "iface/render/render.h"
#include "iface/base/resolver.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/test_support.h"
#include "unit/vrml97/helpers.h"

namespace iface {
namespace {

constexpr float kHalfPi = 1.57079632679f;

// A camera on +Z at `distance` looking down -Z (the default Viewpoint's direction).
Camera frontCamera(float distance, float fov) {
  Camera c;
  c.position = {0, 0, distance};
  c.field_of_view = fov;
  c.near_distance = 0.1f;
  return c;
}

RenderOptions plain(int w, int h) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.supersample = 1;
  o.background = Vec3{0, 0, 0};
  return o;
}

Image draw(const std::string& body, const RenderOptions& o, DiagnosticSink* out_sink = nullptr) {
  auto p = test::parse(std::string(test::kHeader) + body);
  EXPECT_FALSE(p.sink.hasErrors()) << p.all();
  DiagnosticSink sink;
  Image img = renderScene(*p.scene, o, sink);
  if (out_sink) out_sink->append(sink);
  return img;
}

bool isBlack(Rgba c) {
  return c.r == 0 && c.g == 0 && c.b == 0;
}

// A flat square from (-h, -h) to (h, h) at depth z, counter-clockwise seen from +Z (facing +Z).
std::string square(float h, float z, const std::string& appearance, const std::string& extra = "") {
  auto n = [](float f) { return std::to_string(f); };
  return "Shape { appearance Appearance { " + appearance + " } geometry IndexedFaceSet { " + extra +
         " coord Coordinate { point [ " + n(-h) + " " + n(-h) + " " + n(z) + ", " + n(h) + " " + n(-h) + " " + n(z) +
         ", " + n(h) + " " + n(h) + " " + n(z) + ", " + n(-h) + " " + n(h) + " " + n(z) +
         " ] } coordIndex [ 0 1 2 3 -1 ] } }\n";
}

TEST(Render, UnitCubeFromTheFrontCoversTheHandComputedRectangle) {
  // Fitted front view of a unit Box (corners at +-0.5), fov 45 degrees, margin 1.1, 110x110.
  // The camera distance D makes the nearest corners (z = +0.5) fill 1/1.1 of the half-width:
  //   D = 0.5 + 1.1 * 0.5 / tan(22.5 deg) = 0.5 + 1.327817 = 1.827817.
  // The front face (depth D - 0.5 = 1.327817) projects to x_ndc = 0.5 / (1.327817 * 0.414214)
  // = 1/1.1, i.e. pixel x = (1 +- 1/1.1) / 2 * 110 = 5 .. 105. The side faces are edge-on and
  // the back face is smaller, so the covered pixels are exactly columns and rows 5..104.
  RenderOptions o = plain(110, 110);
  o.frame_margin = 1.1f;
  o.field_of_view = 0.785398f;
  Image img = draw(
      "Shape { appearance Appearance { material Material { diffuseColor 1 1 1 } } geometry Box { size 1 1 1 } }", o);
  ASSERT_EQ(img.width, 110);
  ASSERT_EQ(img.height, 110);
  int wrong = 0;
  for (int y = 0; y < 110; ++y)
    for (int x = 0; x < 110; ++x) {
      bool inside = x >= 5 && x < 105 && y >= 5 && y < 105;
      if (inside == isBlack(img.at(x, y))) ++wrong;
    }
  EXPECT_EQ(wrong, 0);
  EXPECT_TRUE(isBlack(img.at(4, 50)));
  EXPECT_FALSE(isBlack(img.at(5, 50)));
  EXPECT_FALSE(isBlack(img.at(104, 50)));
  EXPECT_TRUE(isBlack(img.at(105, 50)));
  EXPECT_TRUE(isBlack(img.at(50, 4)));
  EXPECT_TRUE(isBlack(img.at(50, 105)));
}

TEST(Render, FrameCameraDistancesByHand) {
  Bounds box;
  box.add({-1, -1, -1});
  box.add({1, 1, 1});
  // D = 1 + 1.12 * 1 / tan(22.5 deg) = 1 + 1.12 / 0.4142136 = 3.703926.
  const float d = 1 + 1.12f / 0.41421356f;
  Camera left = frameCamera(box, View::kLeft, 1.0f, 0.785398f, 1.12f);
  EXPECT_NEAR(left.position.x, -d, 1e-4);
  EXPECT_NEAR(left.position.y, 0, 1e-5);
  EXPECT_NEAR(left.position.z, 0, 1e-4);
  // It looks down +X.
  Vec3 fwd = left.orientation.rotate({0, 0, -1});
  EXPECT_NEAR(fwd.x, 1, 1e-5);
  Camera top = frameCamera(box, View::kTop, 1.0f, 0.785398f, 1.12f);
  EXPECT_NEAR(top.position.y, d, 1e-4);
  // On top, -Z of the scene is up in the picture.
  Vec3 up = top.orientation.rotate({0, 1, 0});
  EXPECT_NEAR(up.z, -1, 1e-5);
  Camera right = frameCamera(box, View::kRight, 1.0f, 0.785398f, 1.12f);
  EXPECT_NEAR(right.position.x, d, 1e-4);
  // A 2:1 picture: the vertical angle is the smaller one (clause 6.53), the horizontal tangent
  // doubles, so the height decides: D is the same as for a square picture.
  Camera wide = frameCamera(box, View::kFront, 2.0f, 0.785398f, 1.12f);
  EXPECT_NEAR(wide.position.z, d, 1e-4);
}

TEST(Render, ViewpointCameraFollowsItsTransform) {
  auto p = test::parse(std::string(test::kHeader) +
                       "Transform { translation 1 0 0 children Viewpoint { position 0 0 5 fieldOfView 0.5 } }\n" +
                       square(1, 0, "material Material {}"));
  ASSERT_FALSE(p.sink.hasErrors()) << p.all();
  RenderOptions o;
  o.view = View::kViewpoint;
  DiagnosticSink sink;
  Camera c = cameraFor(*p.scene, o, sink);
  EXPECT_NEAR(c.position.x, 1, 1e-5);
  EXPECT_NEAR(c.position.z, 5, 1e-5);
  EXPECT_NEAR(c.field_of_view, 0.5f, 1e-6);
  EXPECT_EQ(sink.warningCount(), 0u);
}

TEST(Render, NearQuadHidesFarQuadWhateverTheOrder) {
  // Emissive colours with a black diffuse colour: every light adds 0 (clause 4.14.4), so the
  // pixel is exactly the emissive colour.
  const std::string red = "material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 }";
  const std::string blue = "material Material { diffuseColor 0 0 0 emissiveColor 0 0 1 }";
  RenderOptions o = plain(40, 40);
  o.camera = frontCamera(5, 0.785398f);
  for (int order = 0; order < 2; ++order) {
    std::string near_q = square(1, 0, red), far_q = square(1, -1, blue);
    Image img = draw(order == 0 ? near_q + far_q : far_q + near_q, o);
    EXPECT_EQ(img.at(20, 20), (Rgba{255, 0, 0, 255})) << "order " << order;
  }
  // The far quad is larger than the near one on screen when it is bigger: its rim shows blue.
  // Near square half-size 0.5 at depth 5: x_ndc = 0.5 / (5 * 0.414214) = 0.2414 -> pixels 15.2..24.8.
  // Far square half-size 2 at depth 6: x_ndc = 2 / (6 * 0.414214) = 0.8047 -> pixels 3.9..36.1.
  Image img = draw(square(0.5f, 0, red) + square(2, -1, blue), o);
  EXPECT_EQ(img.at(20, 20), (Rgba{255, 0, 0, 255}));
  EXPECT_EQ(img.at(8, 20), (Rgba{0, 0, 255, 255}));
  EXPECT_EQ(img.at(1, 20), (Rgba{0, 0, 0, 255}));
}

TEST(Render, SolidCullsBackFacesTwoSidedDrawsThem) {
  // The square turned half a turn about Y faces -Z: the camera on +Z sees its back.
  const std::string app = "material Material { diffuseColor 0 0 0 emissiveColor 0 1 0 }";
  RenderOptions o = plain(20, 20);
  o.camera = frontCamera(5, 0.785398f);
  Image culled = draw("Transform { rotation 0 1 0 3.14159265 children " + square(1, 0, app, "solid TRUE") + " }", o);
  EXPECT_TRUE(isBlack(culled.at(10, 10)));
  Image drawn = draw("Transform { rotation 0 1 0 3.14159265 children " + square(1, 0, app, "solid FALSE") + " }", o);
  EXPECT_EQ(drawn.at(10, 10), (Rgba{0, 255, 0, 255}));
  // Facing the camera, solid TRUE is drawn.
  Image front = draw(square(1, 0, app, "solid TRUE"), o);
  EXPECT_EQ(front.at(10, 10), (Rgba{0, 255, 0, 255}));
}

TEST(Render, PixelTextureTwoByTwoSampledAtTexelCentres) {
  // A 2x2 RGB PixelTexture, pixels from the lower left (clause 5.5): red, green (bottom row),
  // blue, white (top row). No Material: unlit, the colour is the texture's (clause 6.3).
  // The square -1..1 at z = 0, seen from z = 1 with a 90 degree field of view, fills the 2x2
  // picture exactly (tan 45 deg * 1 = 1); pixel centres fall on s, t = 0.25 and 0.75, the
  // texel centres, so bilinear filtering returns each texel unmixed.
  RenderOptions o = plain(2, 2);
  o.camera = frontCamera(1, kHalfPi);
  Image img = draw(square(1, 0, "texture PixelTexture { image 2 2 3 0xFF0000 0x00FF00 0x0000FF 0xFFFFFF }",
                          "texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1 ] }"),
                   o);
  EXPECT_EQ(img.at(0, 1), (Rgba{255, 0, 0, 255}));      // bottom left
  EXPECT_EQ(img.at(1, 1), (Rgba{0, 255, 0, 255}));      // bottom right
  EXPECT_EQ(img.at(0, 0), (Rgba{0, 0, 255, 255}));      // top left
  EXPECT_EQ(img.at(1, 0), (Rgba{255, 255, 255, 255}));  // top right
}

TEST(Render, TextureTransformTranslatesCoordinates) {
  // Clause 6.53: Tc' = -C x S x R x C x T x Tc. A translation of 0.5 in s moves every coordinate
  // half a texture to the right; with repeatS the left column now samples s = 0.75 (green, white)
  // and the right column s = 1.25 = 0.25 (red, blue).
  RenderOptions o = plain(2, 2);
  o.camera = frontCamera(1, kHalfPi);
  Image img = draw(square(1, 0,
                          "texture PixelTexture { image 2 2 3 0xFF0000 0x00FF00 0x0000FF 0xFFFFFF } "
                          "textureTransform TextureTransform { translation 0.5 0 }",
                          "texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1 ] }"),
                   o);
  EXPECT_EQ(img.at(0, 1), (Rgba{0, 255, 0, 255}));
  EXPECT_EQ(img.at(1, 1), (Rgba{255, 0, 0, 255}));
  EXPECT_EQ(img.at(0, 0), (Rgba{255, 255, 255, 255}));
  EXPECT_EQ(img.at(1, 0), (Rgba{0, 0, 255, 255}));
}

TEST(Render, ImageTextureUrlResolvesNextToTheSceneFile) {
  std::string dir = test::tempDir("render-image-texture");
  Image tex(2, 1);
  tex.set(0, 0, {10, 200, 30, 255});
  tex.set(1, 0, {10, 200, 30, 255});
  ASSERT_TRUE(tex.savePng(dir + "/green.png").ok());
  test::writeText(dir + "/scene.wrl",
                  std::string(test::kHeader) + square(1, 0, "texture ImageTexture { url \"green.png\" }",
                                                      "texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1 ] }"));
  DiagnosticSink sink;
  auto scene = parseVrmlFile(dir + "/scene.wrl", {}, sink);
  ASSERT_FALSE(sink.hasErrors());
  RenderOptions o = plain(4, 4);
  o.camera = frontCamera(1, kHalfPi);
  Image img = renderScene(*scene, o, sink);
  EXPECT_EQ(sink.warningCount(), 0u);
  EXPECT_EQ(img.at(1, 1), (Rgba{10, 200, 30, 255}));
}

TEST(Render, SharedTextureCacheDecodesEachFileOnce) {
  // Two scenes (as a contact sheet's tiles are) with the same ImageTexture: one shared cache reads
  // the file once, and both pictures are what a render with its own cache draws.
  std::string dir = test::tempDir("render-shared-texture");
  Image tex(1, 1);
  tex.set(0, 0, {200, 40, 90, 255});
  ASSERT_TRUE(tex.savePng(dir + "/pink.png").ok());
  const std::string text = std::string(test::kHeader) + square(1, 0, "texture ImageTexture { url \"pink.png\" }",
                                                               "texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1 ] }");
  test::writeText(dir + "/scene.wrl", text);
  DiagnosticSink sink;
  auto a = parseVrmlFile(dir + "/scene.wrl", {}, sink);
  auto b = parseVrmlFile(dir + "/scene.wrl", {}, sink);
  ASSERT_FALSE(sink.hasErrors());
  RenderOptions own = plain(4, 4);
  own.camera = frontCamera(1, kHalfPi);
  RenderOptions shared = own;
  shared.textures = std::make_shared<TextureCache>(defaultFileResolver(), dir);
  Image expect = renderScene(*a, own, sink);
  EXPECT_EQ(expect.at(1, 1), (Rgba{200, 40, 90, 255}));
  EXPECT_EQ(renderScene(*a, shared, sink).rgba, expect.rgba);
  EXPECT_EQ(renderScene(*b, shared, sink).rgba, expect.rgba);
  EXPECT_EQ(shared.textures->filesDecoded(), 1u);
  EXPECT_EQ(sink.warningCount(), 0u);
}

TEST(Render, MissingTextureIsAWarningAndDrawsTheMaterial) {
  DiagnosticSink sink;
  RenderOptions o = plain(4, 4);
  o.camera = frontCamera(1, kHalfPi);
  Image img = draw(square(1, 0,
                          "material Material { diffuseColor 0 0 0 emissiveColor 1 1 0 } "
                          "texture ImageTexture { url \"no-such-file.png\" }"),
                   o, &sink);
  EXPECT_EQ(sink.warningCount(), 1u);
  EXPECT_EQ(img.at(1, 1), (Rgba{255, 255, 0, 255}));
}

TEST(Render, SurfaceFacingTheLightIsBrighter) {
  // One DirectionalLight travelling down -Z, no headlight, Material ambientIntensity 0: the
  // diffuse term alone, diffuse x (N . L) (clause 4.14.4). Facing the light: N . L = 1, 255.
  // Turned 60 degrees about Y: N . L = cos 60 = 0.5, 127.5.
  const std::string app = "material Material { diffuseColor 1 1 1 ambientIntensity 0 }";
  const std::string lights = "NavigationInfo { headlight FALSE } DirectionalLight { direction 0 0 -1 }\n";
  RenderOptions o = plain(20, 20);
  o.camera = frontCamera(5, 0.785398f);
  for (Shading sh : {Shading::kPerPixel, Shading::kGouraud}) {
    o.shading = sh;
    Image facing = draw(lights + square(1, 0, app), o);
    Image turned = draw(lights + "Transform { rotation 0 1 0 1.04719755 children " + square(1, 0, app) + " }", o);
    EXPECT_EQ(facing.at(10, 10).r, 255);
    EXPECT_NEAR(turned.at(10, 10).r, 127.5, 1.0);
    EXPECT_GT(facing.at(10, 10).r, turned.at(10, 10).r);
  }
}

TEST(Render, LightScopeIsItsParentGroup) {
  // Clause 6.16: a DirectionalLight lights only its siblings and their descendants. The light is
  // inside the first Group; the second square, outside it, gets no light: black.
  const std::string app = "material Material { diffuseColor 1 1 1 ambientIntensity 0 }";
  RenderOptions o = plain(40, 20);
  o.camera = frontCamera(5, 0.785398f);
  Image img = draw(
      "NavigationInfo { headlight FALSE }\n"
      "Group { children [ DirectionalLight { direction 0 0 -1 } Transform { translation -1.2 0 0 children " +
          square(0.5f, 0, app) + " } ] }\n" + "Transform { translation 1.2 0 0 children " + square(0.5f, 0, app) + " }",
      o);
  // Square centres at x = -1.2 and 1.2, depth 5; tan_x = 0.414214 * 2 (the 2:1 picture):
  // x_ndc = 1.2 / (5 * 0.828427) = 0.2897 -> pixel 40 * (1 -+ 0.2897) / 2 = 14.2 and 25.8.
  EXPECT_EQ(img.at(14, 10).r, 255);
  EXPECT_TRUE(isBlack(img.at(26, 10)));
}

TEST(Render, HalfTransparentOverOpaque) {
  // Transparency 0.5 red over opaque blue: 0.5 x (1, 0, 0) + 0.5 x (0, 0, 1) = (127.5, 0, 127.5).
  RenderOptions o = plain(20, 20);
  o.camera = frontCamera(5, 0.785398f);
  Image img = draw(square(1, 0, "material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 transparency 0.5 }") +
                       square(1, -1, "material Material { diffuseColor 0 0 0 emissiveColor 0 0 1 }"),
                   o);
  Rgba c = img.at(10, 10);
  EXPECT_NEAR(c.r, 127.5, 1.0);
  EXPECT_EQ(c.g, 0);
  EXPECT_NEAR(c.b, 127.5, 1.0);
}

TEST(Render, ColorNodeWithoutMaterialIsUnlit) {
  // No Material: lighting is off and the Color node gives the colour as it is (clause 4.14.2).
  RenderOptions o = plain(20, 20);
  o.camera = frontCamera(5, 0.785398f);
  Image img = draw(square(1, 0, "", "colorPerVertex FALSE color Color { color [ 0.2 0.4 0.6 ] }"), o);
  // 0.2 x 255 = 51, 0.4 x 255 = 102, 0.6 x 255 = 153.
  EXPECT_EQ(img.at(10, 10), (Rgba{51, 102, 153, 255}));
}

TEST(Render, SupersamplingBlendsEdges) {
  // A square whose right edge falls in the middle of a pixel column: with 4x4 samples that
  // column is half covered. The camera at 1 with 90 degrees sees -1..1 over 8 pixels (0.25 per
  // pixel); a square from -1 to 0.125 ends half way through pixel 4 (0.0 .. 0.25).
  RenderOptions o = plain(8, 8);
  o.camera = frontCamera(1, kHalfPi);
  o.supersample = 4;
  Image img = draw(
      "Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 1 1 } } "
      "geometry IndexedFaceSet { coord Coordinate { point [ -1 -1 0, 0.125 -1 0, 0.125 1 0, -1 1 0 ] } "
      "coordIndex [ 0 1 2 3 ] } }",
      o);
  EXPECT_EQ(img.at(3, 4).r, 255);
  EXPECT_NEAR(img.at(4, 4).r, 127.5, 1.0);
  EXPECT_EQ(img.at(5, 4).r, 0);
}

TEST(Render, SameInputSamePixels) {
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.view = View::kThreeQuarter;
  const std::string body =
      "Shape { appearance Appearance { material Material { specularColor 1 1 1 } } geometry Sphere {} }";
  Image a = draw(body, o), b = draw(body, o);
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(Image, PngRoundTrip) {
  Image img(3, 2);
  img.set(0, 0, {1, 2, 3, 255});
  img.set(1, 0, {250, 0, 7, 128});
  img.set(2, 1, {0, 0, 0, 0});
  auto d = decodeImage(img.encodePng());
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->image.width, 3);
  EXPECT_EQ(d->image.height, 2);
  EXPECT_EQ(d->components, 4);
  EXPECT_EQ(d->image.rgba, img.rgba);
}

TEST(Image, DecodeGarbageFails) {
  auto d = decodeImage("not an image");
  EXPECT_FALSE(d.ok());
  EXPECT_NE(d.error().find("cannot decode"), std::string::npos);
}

TEST(Image, SavePngToAMissingDirectoryFails) {
  Image img(2, 2);
  EXPECT_FALSE(img.savePng("/nonexistent-dir/x.png").ok());
}

TEST(Image, LabelTextDrawsInsideItsBox) {
  Image img(80, 30, {0, 0, 0, 255});
  drawText(img, 10, 5, "Ahh", {255, 255, 255, 255}, 1);
  const int w = textWidth("Ahh", 1), h = textHeight("Ahh", 1);
  ASSERT_GT(w, 0);
  ASSERT_GT(h, 0);
  int inside = 0, outside = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      if (isBlack(img.at(x, y))) continue;
      bool in = x >= 10 && x < 10 + w && y >= 5 && y < 5 + h;
      (in ? inside : outside)++;
    }
  EXPECT_GT(inside, 10);
  EXPECT_EQ(outside, 0);
  // The glyphs are rectangles on whole font units: at scale 2 each covers four times the pixels.
  Image big(160, 60, {0, 0, 0, 255});
  drawText(big, 0, 0, "Ahh", {255, 255, 255, 255}, 2);
  int big_count = 0;
  for (int y = 0; y < big.height; ++y)
    for (int x = 0; x < big.width; ++x) big_count += isBlack(big.at(x, y)) ? 0 : 1;
  EXPECT_EQ(big_count, 4 * inside);
  EXPECT_EQ(textWidth("Ahh", 2), 2 * w);
}

}  // namespace
}  // namespace iface

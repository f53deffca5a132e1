# The preview rasterizer. stb (image decoding, PNG writing, bitmap font) is compiled as static
# functions inside image.cpp only; no stb type reaches a header.
iface_add_library(iface_render
  SOURCES image.cpp texture.cpp render.cpp
  DEPS iface_geom iface_vrml97
  PRIVATE_DEPS PkgConfig::STB)

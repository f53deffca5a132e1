iface_add_library(iface_vrml97
  SOURCES parser.cpp urls.cpp
  DEPS iface_scene)

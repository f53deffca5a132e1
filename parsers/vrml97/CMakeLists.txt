iface_add_library(iface_vrml97
  SOURCES parser.cpp
  DEPS iface_scene)

iface_add_library(iface_vrml97
  SOURCES parser.cpp extensions.cpp
  DEPS iface_scene iface_vrml1)

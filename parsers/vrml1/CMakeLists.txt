iface_add_library(iface_vrml1
  SOURCES vrml1.cpp
  DEPS iface_scene)

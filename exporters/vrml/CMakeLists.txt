iface_add_library(iface_vrml_writer
  SOURCES writer.cpp
  DEPS iface_scene)

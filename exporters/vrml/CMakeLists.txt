iface_add_library(iface_vrml_writer
  SOURCES writer.cpp
  DEPS iface_scene)

# Baking animations into VRML97 interpolators.
iface_add_library(iface_vrml_bake
  SOURCES bake.cpp sound.cpp
  DEPS iface_rig iface_anim iface_bake iface_vrml_writer)

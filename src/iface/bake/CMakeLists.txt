iface_add_library(iface_bake
  SOURCES reduce.cpp baked.cpp
  DEPS iface_base iface_rig iface_anim)

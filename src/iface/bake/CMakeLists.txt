iface_add_library(iface_bake
  SOURCES reduce.cpp
  DEPS iface_base)

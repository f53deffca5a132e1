iface_add_library(iface_tri
  SOURCES tri.cpp
  DEPS iface_base)

iface_add_library(iface_geom
  SOURCES ifs.cpp topology.cpp subdivide.cpp primitives.cpp flatten.cpp
  DEPS iface_scene
  PRIVATE_DEPS iface_openmesh Threads::Threads)

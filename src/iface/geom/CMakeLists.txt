iface_add_library(iface_geom
  SOURCES ifs.cpp normals_openmesh.cpp primitives.cpp flatten.cpp
  DEPS iface_scene
  PRIVATE_DEPS iface_openmesh Threads::Threads)

iface_add_library(iface_rig
  SOURCES rig.cpp keys.cpp extract.cpp pose.cpp normals.cpp refine.cpp rig_file.cpp rig_mesh_section.cpp morph.cpp
  DEPS iface_geom iface_vrml97 iface_vrml_writer
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# The node table generator runs at build time on the spec table kept beside it.
add_executable(iface_gen_node_table gen_node_table.cpp)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/node_table.gen.cpp)
add_custom_command(
  OUTPUT ${_gen}
  COMMAND iface_gen_node_table ${CMAKE_CURRENT_SOURCE_DIR}/vrml97-nodes.tsv ${_gen}
  DEPENDS iface_gen_node_table ${CMAKE_CURRENT_SOURCE_DIR}/vrml97-nodes.tsv
  COMMENT "Generating the VRML97 node table from vrml97-nodes.tsv")

iface_add_library(iface_scene
  SOURCES field.cpp node.cpp resources.cpp scene_compare.cpp stats.cpp expand.cpp interpolate.cpp ${_gen}
  DEPS iface_base)

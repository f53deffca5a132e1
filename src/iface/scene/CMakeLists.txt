# The node table generator runs at build time on the spec table kept beside it.
add_executable(iface_gen_node_table gen_node_table.cpp)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/node_table.gen.cpp)
# The typed field keys (iface/scene/node_fields.h, see field_key.h) go to the generated-headers tree.
set(_gen_h ${CMAKE_BINARY_DIR}/generated/iface/scene/node_fields.h)
add_custom_command(
  OUTPUT ${_gen} ${_gen_h}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated/iface/scene
  COMMAND iface_gen_node_table ${CMAKE_CURRENT_SOURCE_DIR}/vrml97-nodes.tsv ${_gen} ${_gen_h}
  DEPENDS iface_gen_node_table ${CMAKE_CURRENT_SOURCE_DIR}/vrml97-nodes.tsv
  COMMENT "Generating the VRML97 node table from vrml97-nodes.tsv")

iface_add_library(iface_scene
  SOURCES field.cpp node.cpp resources.cpp scene_compare.cpp stats.cpp expand.cpp interpolate.cpp ${_gen} ${_gen_h}
  DEPS iface_base)
# Code that uses the typed field keys adds ${CMAKE_BINARY_DIR}/generated to its include path.

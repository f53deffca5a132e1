# The Python module `iface` (docs/python.md), built into ${CMAKE_BINARY_DIR}/python. pybind11 and
# numpy come from Debian (python3-pybind11, python3-numpy); tests/python runs pytest on it.
pybind11_add_module(iface_python MODULE iface_python.cpp)
set_target_properties(iface_python PROPERTIES OUTPUT_NAME iface LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(iface_python PRIVATE iface_vrml97 iface_vrml_writer iface_rig iface_geom iface_anim_parsers
  iface_vrml_bake iface_warnings)
if(IFACE_WITH_GLTF)
  target_link_libraries(iface_python PRIVATE iface_gltf)
  target_compile_definitions(iface_python PRIVATE IFACE_HAVE_GLTF=1)
endif()

add_subdirectory(vrml)
if(IFACE_WITH_GLTF)
  add_subdirectory(gltf)
endif()

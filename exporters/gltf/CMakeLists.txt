# tinygltf is compiled here, once, with hidden visibility (docs/building.md explains the clash
# with Debian's libdraco.so). It is about 15 s and 460 MB of compiler memory: its own target.
add_library(iface_tinygltf STATIC tinygltf_impl.cpp)
target_include_directories(iface_tinygltf SYSTEM PUBLIC ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(iface_tinygltf PUBLIC nlohmann_json::nlohmann_json PkgConfig::STB)
set_target_properties(iface_tinygltf PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

iface_add_library(iface_gltf
  SOURCES scene_export.cpp json_out.cpp byte_buffer.cpp rig_export.cpp interp_export.cpp draco.cpp meshopt.cpp merge.cpp sound.cpp
  DEPS iface_rig iface_anim iface_render iface_bake EXPORT gltf
  PRIVATE_DEPS iface_tinygltf draco::draco Eigen3::Eigen meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)

# glTF export: read back with tinygltf (gltf_test), and checked by the Khronos validator and
# three.js (gltf_tools_test, which needs the npm tools that scripts/setup installs).
iface_add_gtest(gltf_test
  SOURCES gltf_test.cpp
  DEPS iface_gltf iface_tinygltf iface_vrml97 LABELS gltf)

iface_add_gtest(gltf_tools_test
  SOURCES gltf_tools_test.cpp
  DEPS iface_base nlohmann_json::nlohmann_json LABELS gltf TIMEOUT 1800)
add_dependencies(gltf_tools_test iface gltf_test)

# Dependencies come from Debian packages only (scripts/setup installs them).
# See docs/building.md for why tinygltf is compiled here instead of linking libtinygltf.so.

find_package(ZLIB REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)   # the package ships no version file: no version argument
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

if(IFACE_WITH_GLTF)
  find_package(Eigen3 CONFIG REQUIRED)   # Draco's scene headers include Eigen
  find_package(draco CONFIG REQUIRED)
  find_package(meshoptimizer CONFIG REQUIRED)
  # tinygltf's header must exist, but its shared library is never linked: Debian's libdraco.so
  # exports its own older copy of tinygltf and stb_image, and linking both makes one copy serve both.
  find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
endif()

if(IFACE_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
if(IFACE_BENCH AND NOT IFACE_SANITIZE AND NOT IFACE_FUZZ)
  find_package(benchmark CONFIG REQUIRED)
endif()

# OpenMesh's exported targets carry no namespace; wrap them so they are included as system headers
# (their headers do not build warning-free under -Wshadow/-Wpedantic).
add_library(iface_openmesh INTERFACE)
target_link_libraries(iface_openmesh INTERFACE OpenMeshCore OpenMeshTools)
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
if(_om_inc)
  target_include_directories(iface_openmesh SYSTEM INTERFACE ${_om_inc})
endif()
target_compile_definitions(iface_openmesh INTERFACE _USE_MATH_DEFINES)

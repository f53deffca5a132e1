# Dependencies come from Debian packages only (scripts/setup installs them).
# See docs/building.md for why tinygltf is compiled here instead of linking libtinygltf.so.

find_package(ZLIB REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)   # the package ships no version file: no version argument
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# Speech (docs/lipsync.md): PocketSphinx 5prealpha + sphinxbase (BSD), libsndfile (LGPL, shared
# library only), libsamplerate (BSD).
# Debian's pocketsphinx.pc names /usr/include/sphinxbase, which does not exist (the headers are in
# /usr/include/<triplet>/sphinxbase): an imported target would be rejected, so build one from the
# directories that exist.
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)
# Its headers only: the speech library loads the library itself at first use (recognize.cpp).
add_library(iface_pocketsphinx_headers INTERFACE)
foreach(_dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
  if(EXISTS "${_dir}")
    target_include_directories(iface_pocketsphinx_headers SYSTEM INTERFACE "${_dir}")
  endif()
endforeach()
pkg_check_modules(SNDFILE REQUIRED sndfile)
# Its headers only, likewise (audio.cpp).
add_library(iface_sndfile_headers INTERFACE)
target_include_directories(iface_sndfile_headers SYSTEM INTERFACE ${SNDFILE_INCLUDE_DIRS})
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)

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

# Python bindings (docs/python.md): pybind11 and numpy from Debian (python3-pybind11, python3-dev,
# python3-numpy; pytest from python3-pytest). Debian's interpreter is preferred over any other one
# earlier on PATH, since that is where those packages are. Not with sanitizers or the fuzzer (the
# module is loaded into an uninstrumented interpreter).
if(NOT IFACE_SANITIZE AND NOT IFACE_FUZZ)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
endif()
if(pybind11_FOUND)
  option(IFACE_PYTHON "Build the Python module (pybind11)" ON)
else()
  option(IFACE_PYTHON "Build the Python module (pybind11)" OFF)
endif()
if(IFACE_PYTHON AND NOT pybind11_FOUND)
  message(FATAL_ERROR "IFACE_PYTHON is ON but pybind11 / Python 3 with numpy was not found "
                      "(apt-get install python3-pybind11 python3-dev python3-numpy)")
endif()

cmake_minimum_required(VERSION 3.25)
project(InterFace VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Real-time facial animation on VRML97: parse, rig, animate, bake, export")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(IFACE_WERROR "Treat compiler warnings as errors (CI builds)" OFF)
option(IFACE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IFACE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(IFACE_TESTS "Build the tests" ON)
option(IFACE_BENCH "Build the benchmarks" ON)
# The sanitizer build only needs the parser and rig; the heavy glTF code can be left out of it.
option(IFACE_WASM "Build the animator in WebAssembly for iface studio (needs em++, Debian emscripten)" ON)
option(IFACE_WITH_GLTF "Build the glTF exporter (tinygltf, Draco, meshoptimizer)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(IfaceWarnings)
include(IfaceDependencies)

# Every project target includes from the repository root (parsers/, exporters/), from src/ and
# from the generated headers (iface/base/version.h: the version above is its one source).
set(IFACE_GENERATED_INCLUDE_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
configure_file(src/iface/base/version.h.in ${IFACE_GENERATED_INCLUDE_DIR}/iface/base/version.h @ONLY)
set(IFACE_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR} ${IFACE_GENERATED_INCLUDE_DIR})

if(IFACE_FUZZ)
  # Coverage instrumentation for every project library, so that the fuzz targets (fuzz/) steer by
  # the readers' branches; libFuzzer's main is linked only into the fuzz executables.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(src)
add_subdirectory(parsers)
add_subdirectory(exporters)
add_subdirectory(src/cli)
if(IFACE_WASM AND IFACE_WITH_GLTF AND NOT IFACE_SANITIZE AND NOT IFACE_FUZZ)
  add_subdirectory(web)
endif()
add_subdirectory(samples)
if(IFACE_PYTHON)
  add_subdirectory(python)
endif()

if(IFACE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IFACE_BENCH AND NOT IFACE_SANITIZE AND NOT IFACE_FUZZ)
  add_subdirectory(bench)
endif()
if(IFACE_FUZZ)
  add_subdirectory(fuzz)
endif()
include(IfaceInstall)

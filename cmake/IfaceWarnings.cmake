# Warning flags for project code (never applied to third-party headers, which are included as SYSTEM).
add_library(iface_warnings INTERFACE)
target_compile_options(iface_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wimplicit-fallthrough -Wformat=2 -Wmissing-declarations)
if(IFACE_WERROR)
  target_compile_options(iface_warnings INTERFACE -Werror)
endif()

if(IFACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# iface_add_library(NAME SOURCES... [DEPS ...] [PRIVATE_DEPS ...] [EXPORT core|gltf|none]): a static
# project library with the common settings. It is installed into the InterFace package's export set
# EXPORT (core unless told otherwise; cmake/IfaceInstall.cmake): in the build tree it includes from
# the repository root and src/, once installed from include/ and include/iface/ (docs/embedding.md).
set_property(GLOBAL PROPERTY IFACE_EXPORTED_core "")
set_property(GLOBAL PROPERTY IFACE_EXPORTED_gltf "")
function(iface_add_library name)
  cmake_parse_arguments(ARG "" "EXPORT" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_EXPORT)
    set(ARG_EXPORT core)
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  foreach(_dir IN LISTS IFACE_INCLUDE_DIRS)
    target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${_dir}>)
  endforeach()
  target_include_directories(${name} PUBLIC $<INSTALL_INTERFACE:include> $<INSTALL_INTERFACE:include/iface>)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE $<BUILD_INTERFACE:iface_warnings> ${ARG_PRIVATE_DEPS})
  string(REGEX REPLACE "^iface_" "" _export_name ${name})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${_export_name})
  if(NOT ARG_EXPORT STREQUAL "none")
    set_property(GLOBAL APPEND PROPERTY IFACE_EXPORTED_${ARG_EXPORT} ${name})
  endif()
endfunction()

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

# iface_add_library(NAME SOURCES... [DEPS ...]): a static project library with the common settings.
function(iface_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${IFACE_INCLUDE_DIRS})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE iface_warnings ${ARG_PRIVATE_DEPS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

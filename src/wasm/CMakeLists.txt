# The animator in WebAssembly (docs/studio.md): the same sources as the native libraries iface_anim,
# iface_anim_parsers and iface_base (less file_io.cpp: no files or zlib in a browser), compiled with
# Debian's Emscripten (em++) into build/web/iface_anim.{mjs,wasm}, which `iface studio` copies into
# its sites. em++ is run directly (one command per source, then a link) rather than through an
# Emscripten toolchain file, so that the native build and the WebAssembly one share one build tree.
#
# Without em++ the module is not built and the studio tests fail with a message saying so; with
# CI=true in the environment the configure step fails instead.
find_program(IFACE_EMXX em++)
if(NOT IFACE_EMXX)
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "em++ (Debian package emscripten) not found: the WebAssembly animator cannot be built")
  endif()
  message(WARNING "em++ (Debian package emscripten) not found: the WebAssembly animator (iface studio) is not built")
  return()
endif()

set(_root ${CMAKE_SOURCE_DIR})
set(IFACE_WASM_SOURCES
  src/wasm/anim_api.cpp src/wasm/no_files.cpp
  src/iface/anim/action.cpp src/iface/anim/compositor.cpp src/iface/anim/curve.cpp src/iface/anim/expressions.cpp
  src/iface/anim/noise.cpp src/iface/anim/runtime.cpp src/iface/anim/script.cpp src/iface/anim/suggest.cpp
  src/iface/anim/timeline.cpp
  parsers/anim/lexer.cpp parsers/anim/action_parser.cpp parsers/anim/expression_parser.cpp
  parsers/anim/script_parser.cpp parsers/anim/load.cpp parsers/anim/live.cpp
  src/iface/base/diagnostics.cpp src/iface/base/text.cpp src/iface/base/math.cpp)
# -O2: the frame cost target (bench/studio_bench.sh) is within 3x native; -fno-exceptions: the
# animator throws none (errors are diagnostics), and without exception support the module is smaller.
set(_flags -std=c++20 -O2 -fno-exceptions -Wall -Wextra -I${_root}/src -I${_root}
    -include ${_root}/src/wasm/from_chars_double.h)
if(IFACE_WERROR)
  list(APPEND _flags -Werror)
endif()
# The Debian packaging runs its optimizer passes with Node and needs its modules on NODE_PATH.
set(_env ${CMAKE_COMMAND} -E env NODE_PATH=/usr/share/nodejs)
set(_objs)
foreach(src ${IFACE_WASM_SOURCES})
  string(REPLACE "/" "_" _o ${src})
  set(_obj ${CMAKE_CURRENT_BINARY_DIR}/obj/${_o}.o)
  add_custom_command(OUTPUT ${_obj}
    COMMAND ${_env} ${IFACE_EMXX} ${_flags} -MD -MF ${_obj}.d -c ${_root}/${src} -o ${_obj}
    DEPENDS ${_root}/${src} ${_root}/src/wasm/from_chars_double.h
    DEPFILE ${_obj}.d
    COMMENT "em++ ${src}" VERBATIM)
  list(APPEND _objs ${_obj})
endforeach()

set(_out ${CMAKE_BINARY_DIR}/web)
add_custom_command(OUTPUT ${_out}/iface_anim.mjs ${_out}/iface_anim.wasm
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
  COMMAND ${_env} ${IFACE_EMXX} -O2 -fno-exceptions ${_objs}
    -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createAnimatorModule -sALLOW_MEMORY_GROWTH=1
    # web only: 3.1.6's Node branch of an ES6 module uses __dirname (a ReferenceError); in Node the
    # caller passes wasmBinary and the web branch never fetches.
    -sENVIRONMENT=web
    -sEXPORTED_RUNTIME_METHODS=UTF8ToString,stringToUTF8,lengthBytesUTF8 -sEXPORTED_FUNCTIONS=_malloc,_free
    -o ${_out}/iface_anim.mjs
  DEPENDS ${_objs}
  COMMENT "em++ -> web/iface_anim.wasm" VERBATIM)
# The JavaScript class over the module (web/animator.mjs) goes beside it.
add_custom_command(OUTPUT ${_out}/animator.mjs
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/web/animator.mjs ${_out}/animator.mjs
  DEPENDS ${CMAKE_SOURCE_DIR}/web/animator.mjs VERBATIM)
add_custom_target(iface_wasm ALL DEPENDS ${_out}/iface_anim.mjs ${_out}/iface_anim.wasm ${_out}/animator.mjs)

# The studio page (docs/studio.md), assembled in build/web with the WebAssembly animator
# (src/wasm) and three.js from the npm packages the setup installs in tools/node. `iface studio`
# copies this folder into the sites it writes (IFACE_WEB_DIR; the environment variable of the
# same name overrides it).
set(_out ${CMAKE_BINARY_DIR}/web)
set(_three ${CMAKE_SOURCE_DIR}/tools/node/node_modules/three)
set(_page index.html studio.js studio.css)  # animator.mjs: src/wasm/CMakeLists.txt
set(_outputs)
foreach(f ${_page})
  add_custom_command(OUTPUT ${_out}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${_out}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND _outputs ${_out}/${f})
endforeach()
# three.js (MIT): the module build, GLTFLoader and the one helper it imports.
set(_three_files
  "build/three.module.min.js|three/three.module.min.js"
  "build/three.core.min.js|three/three.core.min.js"
  "examples/jsm/loaders/GLTFLoader.js|three/addons/loaders/GLTFLoader.js"
  "examples/jsm/utils/BufferGeometryUtils.js|three/addons/utils/BufferGeometryUtils.js"
  "LICENSE|three/LICENSE")
if(EXISTS ${_three}/package.json)
  foreach(pair ${_three_files})
    string(REPLACE "|" ";" pair "${pair}")
    list(GET pair 0 from)
    list(GET pair 1 to)
    add_custom_command(OUTPUT ${_out}/${to}
      COMMAND ${CMAKE_COMMAND} -E copy ${_three}/${from} ${_out}/${to}
      DEPENDS ${_three}/${from} VERBATIM)
    list(APPEND _outputs ${_out}/${to})
  endforeach()
else()
  message(WARNING "three.js is not installed in tools/node (npm ci there, or scripts/setup): iface studio cannot write sites")
endif()
add_custom_target(iface_web ALL DEPENDS ${_outputs})

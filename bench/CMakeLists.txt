# Benchmarks: speed and memory as ratios to baselines measured in the same run (not timed tests).
add_library(iface_bench_support STATIC bench_support.cpp)
target_include_directories(iface_bench_support PUBLIC ${IFACE_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iface_bench_support PUBLIC iface_base)

function(iface_add_bench name)
  add_executable(${name} ${ARGN})
  # bench_support.cpp replaces operator new/delete; link it whole so the hooks are used.
  target_link_libraries(${name} PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,iface_bench_support>" iface_warnings)
  target_compile_definitions(${name} PRIVATE IFACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

iface_add_bench(parse_bench parse_bench.cpp)
target_link_libraries(parse_bench PRIVATE iface_vrml97)


iface_add_bench(anim_bench anim_bench.cpp)
target_link_libraries(anim_bench PRIVATE iface_anim_parsers benchmark::benchmark)

iface_add_bench(rig_bench rig_bench.cpp)
target_link_libraries(rig_bench PRIVATE iface_rig ZLIB::ZLIB)
target_include_directories(rig_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # unit/rig/rig_bytes.h
target_compile_definitions(rig_bench PRIVATE IFACE_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(rig_bench iface)

iface_add_bench(bake_bench bake_bench.cpp)
target_link_libraries(bake_bench PRIVATE iface_gltf iface_vrml_bake iface_anim_parsers)
target_compile_definitions(bake_bench PRIVATE IFACE_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bake_bench iface)

iface_add_bench(normals_bench normals_bench.cpp)
target_link_libraries(normals_bench PRIVATE iface_rig)
target_compile_definitions(normals_bench PRIVATE IFACE_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(normals_bench iface)

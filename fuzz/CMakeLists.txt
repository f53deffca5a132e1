# libFuzzer targets: configure with clang and -DIFACE_FUZZ=ON (scripts/fuzz does it). The top-level
# CMakeLists instruments every project library (-fsanitize=fuzzer-no-link), so the fuzzer sees
# the coverage of the readers, not only of these harness files.
#
# iface_add_fuzzer(NAME DEPS...): fuzz/NAME.cpp linked with libFuzzer's main.
function(iface_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_definitions(${name} PRIVATE IFACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

iface_add_fuzzer(fuzz_vrml iface_vrml97 iface_vrml_writer)
iface_add_fuzzer(fuzz_actions iface_anim_parsers)
iface_add_fuzzer(fuzz_expressions iface_anim_parsers)
iface_add_fuzzer(fuzz_script iface_anim_parsers)
iface_add_fuzzer(fuzz_live iface_anim_parsers)
iface_add_fuzzer(fuzz_rig iface_rig)
iface_add_fuzzer(fuzz_tri iface_tri)
iface_add_fuzzer(fuzz_render iface_render iface_vrml97)
if(IFACE_WITH_GLTF)
  iface_add_fuzzer(fuzz_gltf iface_gltf iface_vrml97)
  iface_add_fuzzer(fuzz_bake iface_vrml_bake iface_gltf)
  target_compile_definitions(fuzz_bake PRIVATE IFACE_HAVE_GLTF=1)
else()
  iface_add_fuzzer(fuzz_bake iface_vrml_bake)
endif()

# The generated seeds (a small rig, a small TRI head, the sample animation files).
add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE iface_rig iface_anim_parsers)
target_compile_definitions(make_fuzz_seeds PRIVATE IFACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(make_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# libFuzzer targets: configure with clang and -DIFACE_FUZZ=ON (scripts/fuzz does it).
add_executable(fuzz_vrml fuzz_vrml.cpp)
target_link_libraries(fuzz_vrml PRIVATE iface_vrml97 iface_vrml_writer)
target_compile_options(fuzz_vrml PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_vrml PRIVATE -fsanitize=fuzzer)
set_target_properties(fuzz_vrml PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

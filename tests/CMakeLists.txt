include(GoogleTest)

# Where the shared test material lives (the real-world corpus, the FaceGen head). It is read in
# place, never copied. Tests that need it skip with a message when it is absent, and fail when
# the environment variable CI is "true".
set(IFACE_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Shared test material (corpus, faces)")

add_library(iface_test_support STATIC support/test_support.cpp)
target_include_directories(iface_test_support PUBLIC ${IFACE_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iface_test_support PUBLIC GTest::gtest GTest::gmock iface_base)
target_compile_definitions(iface_test_support PUBLIC
  IFACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  IFACE_SHARED_DIR="${IFACE_SHARED_DIR}"
  IFACE_BINARY_DIR="${CMAKE_BINARY_DIR}")

# iface_add_gtest(NAME SOURCES ... DEPS ... LABELS L): one GoogleTest executable; each test case
# becomes a ctest test carrying the label (scripts/test selects "parser|rig" for the sanitizer run).
function(iface_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT;LOCK" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} iface_test_support GTest::gtest_main iface_warnings)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  # One label per executable (gtest_discover_tests does not pass lists through PROPERTIES).
  # LOCK NAME: the cases never run in parallel with others holding the same lock (shared files).
  if(ARG_LOCK)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS ${ARG_LABELS} TIMEOUT ${ARG_TIMEOUT} RESOURCE_LOCK ${ARG_LOCK})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS ${ARG_LABELS} TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()

add_subdirectory(unit)
add_subdirectory(corpus)
add_subdirectory(cli)
if(IFACE_WITH_GLTF)
  add_subdirectory(gltf)
endif()
if(IFACE_WASM AND IFACE_WITH_GLTF AND NOT IFACE_SANITIZE AND NOT IFACE_FUZZ)
  add_subdirectory(studio)
endif()

# The installed package, used from a project of its own (tests/consumer). Installs into a prefix
# inside the build directory; needs the whole build (it installs everything).
add_test(NAME package_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 600)

# The Python module, with pytest: tests/python and the worked example of docs/python.md.
if(IFACE_PYTHON)
  add_test(NAME python_pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --doctest-glob=python.md
            ${CMAKE_CURRENT_SOURCE_DIR}/python ${CMAKE_SOURCE_DIR}/docs/python.md
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_pytest PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;IFACE_PYTHON_DIR=${CMAKE_BINARY_DIR}/python;IFACE_BINARY_DIR=${CMAKE_BINARY_DIR};IFACE_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()

# The verbs live in a library so the CLI tests can call them in-process as well.
iface_add_library(iface_cli_verbs
  SOURCES args.cpp common.cpp cmd_check.cpp cmd_fmt.cpp cmd_info.cpp
    cmd_extract.cpp cmd_refine.cpp cmd_rig.cpp cmd_pose.cpp cmd_import_tri.cpp
    anim_common.cpp cmd_weights.cpp cmd_live.cpp cmd_bake.cpp
    cmd_render.cpp cmd_sheet.cpp cmd_lipsync.cpp bake_sound.cpp
  DEPS iface_vrml97 iface_vrml_writer iface_rig iface_tri iface_render iface_anim_parsers iface_vrml_bake iface_speech Threads::Threads
  EXPORT none)

# The glTF verbs need the glTF exporter (IFACE_WITH_GLTF).
if(IFACE_WITH_GLTF)
  target_sources(iface_cli_verbs PRIVATE cmd_convert.cpp convert_batch.cpp)
  target_link_libraries(iface_cli_verbs PUBLIC iface_gltf)
  target_compile_definitions(iface_cli_verbs PUBLIC IFACE_HAVE_GLTF=1)
  # iface studio: the site (web/, src/wasm) and its server (civetweb, MIT: HTTP and WebSocket).
  if(IFACE_WASM AND NOT IFACE_SANITIZE AND NOT IFACE_FUZZ)
    # Not find_package(civetweb): Debian 12's config file requires /usr/bin/civetweb (another package).
    find_library(IFACE_CIVETWEB_LIB civetweb REQUIRED)
    find_path(IFACE_CIVETWEB_INCLUDE civetweb.h REQUIRED)  # /usr/include: no include flag needed
    target_sources(iface_cli_verbs PRIVATE cmd_studio.cpp)
    # Set on the one file (not the target), so the other verbs keep their compile flags.
    set_source_files_properties(cmd_studio.cpp PROPERTIES
      COMPILE_DEFINITIONS IFACE_WEB_DIR="${CMAKE_BINARY_DIR}/web")
    target_link_libraries(iface_cli_verbs PUBLIC ${IFACE_CIVETWEB_LIB} nlohmann_json::nlohmann_json)
    set(IFACE_HAVE_STUDIO ON)
  endif()
endif()

add_executable(iface main.cpp memory.cpp)
target_link_libraries(iface PRIVATE iface_cli_verbs iface_warnings)
if(IFACE_HAVE_STUDIO)
  set_source_files_properties(main.cpp PROPERTIES COMPILE_DEFINITIONS IFACE_HAVE_STUDIO=1)
endif()
set_target_properties(iface PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

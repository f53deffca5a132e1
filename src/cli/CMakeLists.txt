# The verbs live in a library so the CLI tests can call them in-process as well.
iface_add_library(iface_cli_verbs
  SOURCES args.cpp common.cpp cmd_check.cpp cmd_fmt.cpp cmd_info.cpp
    cmd_extract.cpp cmd_rig.cpp cmd_pose.cpp cmd_import_tri.cpp
    anim_common.cpp cmd_weights.cpp cmd_live.cpp cmd_bake.cpp
    cmd_render.cpp cmd_sheet.cpp cmd_lipsync.cpp bake_sound.cpp
  DEPS iface_vrml97 iface_vrml_writer iface_rig iface_tri iface_render iface_anim_parsers iface_vrml_bake iface_speech Threads::Threads)

# The glTF verbs need the glTF exporter (IFACE_WITH_GLTF).
if(IFACE_WITH_GLTF)
  target_sources(iface_cli_verbs PRIVATE cmd_convert.cpp)
  target_link_libraries(iface_cli_verbs PUBLIC iface_gltf)
  target_compile_definitions(iface_cli_verbs PUBLIC IFACE_HAVE_GLTF=1)
endif()

add_executable(iface main.cpp memory.cpp)
target_link_libraries(iface PRIVATE iface_cli_verbs iface_warnings)
set_target_properties(iface PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

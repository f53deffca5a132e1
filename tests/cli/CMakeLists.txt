# Tests of the `iface` command as users run it: exit codes, stderr format, outputs.
iface_add_gtest(cli_test
  SOURCES cli_test.cpp
  DEPS iface_base LABELS cli)
add_dependencies(cli_test iface)

iface_add_gtest(anim_cli_test
  SOURCES anim_cli_test.cpp
  DEPS iface_base LABELS cli)
add_dependencies(anim_cli_test iface)

# Hostile input and output paths (docs/reliability.md).
iface_add_gtest(hostile_cli_test
  SOURCES hostile_cli_test.cpp
  DEPS iface_base LABELS cli)
add_dependencies(hostile_cli_test iface)

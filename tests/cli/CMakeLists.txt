# Tests of the `iface` command as users run it: exit codes, stderr format, outputs.
iface_add_gtest(cli_test
  SOURCES cli_test.cpp
  DEPS iface_base LABELS cli)
add_dependencies(cli_test iface)

iface_add_gtest(anim_cli_test
  SOURCES anim_cli_test.cpp
  DEPS iface_base LABELS cli)
add_dependencies(anim_cli_test iface)

# Resources under --root, FIFOs, devices and size caps through the verbs. The timeout guards
# against a read that blocks; it is not a speed target.
iface_add_gtest(resolver_cli_test
  SOURCES resolver_cli_test.cpp
  DEPS iface_base LABELS cli TIMEOUT 120)
add_dependencies(resolver_cli_test iface)

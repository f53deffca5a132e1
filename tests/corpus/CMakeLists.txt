# Tests over the real-world corpus in ../shared/corpus (read in place, never copied).
iface_add_gtest(corpus_test
  SOURCES corpus_test.cpp
  DEPS iface_vrml97 iface_vrml_writer LABELS parser TIMEOUT 1800)

# The FaceGen head through import-tri, extract and pose.
iface_add_gtest(facegen_test
  SOURCES facegen_test.cpp
  DEPS iface_rig iface_tri LABELS rig TIMEOUT 1800)
add_dependencies(facegen_test iface)

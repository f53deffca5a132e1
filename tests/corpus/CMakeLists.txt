# Tests over the real-world corpus in ../shared/corpus (read in place, never copied).
iface_add_gtest(corpus_test
  SOURCES corpus_test.cpp
  DEPS iface_vrml97 iface_vrml_writer LABELS parser TIMEOUT 1800)

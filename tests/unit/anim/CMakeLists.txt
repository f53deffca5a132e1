# The animator's unit tests (label anim). alloc_test replaces the global operator new to count
# allocations, so it is an executable of its own.
iface_add_gtest(anim_test
  SOURCES curve_test.cpp envelope_test.cpp action_test.cpp compositor_test.cpp
          runtime_test.cpp action_parser_test.cpp expression_parser_test.cpp
          script_parser_test.cpp live_test.cpp sneeze_test.cpp timeline_test.cpp
          samples_test.cpp
  DEPS iface_anim iface_anim_parsers LABELS anim)

iface_add_gtest(anim_alloc_test
  SOURCES alloc_test.cpp
  DEPS iface_anim iface_anim_parsers LABELS anim)

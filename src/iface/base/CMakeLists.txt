iface_add_library(iface_base
  SOURCES diagnostics.cpp file_io.cpp resolver.cpp text.cpp math.cpp
  DEPS ZLIB::ZLIB)

add_subdirectory(iface/base)
add_subdirectory(iface/scene)

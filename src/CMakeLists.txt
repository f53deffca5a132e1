add_subdirectory(iface/base)
add_subdirectory(iface/scene)
add_subdirectory(iface/geom)
add_subdirectory(iface/anim)

add_subdirectory(vrml97)
add_subdirectory(anim)

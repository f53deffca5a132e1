add_subdirectory(vrml1)
add_subdirectory(vrml97)
add_subdirectory(anim)
add_subdirectory(tri)

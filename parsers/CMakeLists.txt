add_subdirectory(vrml97)

add_subdirectory(vrml)

add_subdirectory(stem)

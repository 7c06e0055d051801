add_subdirectory(neighbors)

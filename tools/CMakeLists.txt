add_subdirectory(ultron)

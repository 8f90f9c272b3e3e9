add_subdirectory(cli_checks)
add_subdirectory(ultron)

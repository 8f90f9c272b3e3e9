# Numeric option checks of `ultron` and `ultron-server`: CLI11 validators
# over lib/common's plain_number, nothing of the codec.
add_library(ultron_cli_checks STATIC cli_checks.cpp)
target_include_directories(ultron_cli_checks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ultron_cli_checks PUBLIC CLI11::CLI11 PRIVATE ultron_common)

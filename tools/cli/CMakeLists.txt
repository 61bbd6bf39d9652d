# The keyrig command-line tool: argument parsing and printing only; the work is in the library.
find_package(CLI11 CONFIG REQUIRED)
file(GLOB KEYRIG_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(keyrig ${KEYRIG_CLI_SOURCES})
target_link_libraries(keyrig PRIVATE keyrig_pipeline keyrig_demo keyrig_io keyrig_core CLI11::CLI11 keyrig_warnings)
install(TARGETS keyrig RUNTIME DESTINATION bin)

# Programs that link only copac::controller: what a stimulator's firmware would be built from.
# The allocation counter is compiled in directly (tests/cpp/support is not a library here).
add_executable(firmware_loop firmware_loop.cc realtime_setup.cc ${PROJECT_SOURCE_DIR}/tests/cpp/support/alloc_counter.cc)
target_include_directories(firmware_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)
target_link_libraries(firmware_loop PRIVATE copac::controller)

add_executable(controller_decisions controller_decisions.cc)
target_link_libraries(controller_decisions PRIVATE copac::controller)

find_package(benchmark REQUIRED)

foreach(name mlp_bench task_step_bench)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE copac::core benchmark::benchmark benchmark::benchmark_main)
endforeach()

add_executable(sac_update_bench sac_update_bench.cc)
target_link_libraries(sac_update_bench PRIVATE copac::core)

# the decision-latency benchmark counts allocations with the tests' malloc interposer
add_executable(stim_search_bench stim_search_bench.cc ${PROJECT_SOURCE_DIR}/tests/cpp/support/alloc_counter.cc)
target_include_directories(stim_search_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)
target_link_libraries(stim_search_bench PRIVATE copac::core)

# what Q calibration does to the world critic (reads the packaged Pendulum world agent)
add_executable(calibration_probe calibration_probe.cc)
target_link_libraries(calibration_probe PRIVATE copac::core)
target_compile_definitions(calibration_probe PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

# MBPO's cost per real step at the sizes of docs/spec.md (reads the packaged Pendulum brain)
add_executable(mbpo_bench mbpo_bench.cc)
target_link_libraries(mbpo_bench PRIVATE copac::core)
target_compile_definitions(mbpo_bench PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

# the deployable controller's Step back to back on the packaged networks (links only the controller)
add_executable(controller_step_bench controller_step_bench.cc)
target_link_libraries(controller_step_bench PRIVATE copac::controller)
target_compile_definitions(controller_step_bench PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

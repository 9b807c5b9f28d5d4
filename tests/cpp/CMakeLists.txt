find_package(GTest REQUIRED)
include(GoogleTest)

# counts heap allocations in a scope, for the no-allocation tests
add_library(copac_test_support STATIC support/alloc_counter.cc)
target_include_directories(copac_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

function(copac_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE copac::core copac_test_support GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

copac_add_test(nn_test
  nn/activation_test.cc
  nn/mlp_test.cc
  nn/adam_test.cc
  nn/binary_io_test.cc
  nn/gaussian_ensemble_test.cc
  support/alloc_counter_test.cc)
copac_add_test(brain_test
  brain/electrodes_test.cc
  brain/mlp_brain_test.cc
  brain/modular_rnn_test.cc
  brain/mrnn_brain_test.cc)
copac_add_test(copac_test
  copac/brain_model_test.cc
  copac/lm_fit_test.cc
  copac/mbar_setup_test.cc
  copac/copac_agent_test.cc
  copac/oracle_policy_test.cc
  copac/policy_checkpoint_test.cc
  copac/fhat_inputs_test.cc
  copac/coprocessor_test.cc
  copac/q_calibration_test.cc
  copac/mbpo_test.cc
  copac/sac_stimulation_policy_test.cc
  copac/stim_search_test.cc)
# the agent's tests use the packaged world critics
target_compile_definitions(copac_test PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
copac_add_test(safety_test
  safety/stim_envelope_test.cc)
# every policy against the envelope, on the packaged Pendulum brain and critics
copac_add_test(envelope_property_test
  safety/envelope_property_test.cc)
target_compile_definitions(envelope_property_test PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
copac_add_test(rl_test
  rl/cql_loss_test.cc
  rl/cql_test.cc
  rl/gaussian_policy_test.cc
  rl/replay_buffer_test.cc
  rl/sac_trainer_test.cc
  rl/twin_worker_test.cc)
copac_add_test(sim_test
  sim/pendulum_test.cc
  sim/mujoco_task_test.cc
  sim/registry_test.cc)
copac_add_test(controller_test
  controller/controller_test.cc
  controller/dense_kernel_test.cc)
# against the agent, with the packaged critics and f-hats
target_link_libraries(controller_test PRIVATE copac::controller)
target_compile_definitions(controller_test PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
# the controller's binaries link no MuJoCo, Python, BLAS or training code
if(COPAC_BUILD_EXAMPLES)
  add_test(NAME controller_link_line
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DREADELF=${CMAKE_READELF}
                   "-DBINARIES=$<TARGET_FILE:firmware_loop>;$<TARGET_FILE:controller_decisions>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/controller/check_link.cmake)
endif()
# ... and the check itself can fail: a binary with the core (MuJoCo, OpenBLAS) must not pass it
add_test(NAME controller_link_line_rejects_the_core
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DREADELF=${CMAKE_READELF}
                 "-DBINARIES=$<TARGET_FILE:controller_test>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/controller/check_link.cmake)
set_tests_properties(controller_link_line_rejects_the_core PROPERTIES WILL_FAIL TRUE)
copac_add_test(render_test
  render/mujoco_renderer_test.cc)
target_link_libraries(render_test PRIVATE copac::render)

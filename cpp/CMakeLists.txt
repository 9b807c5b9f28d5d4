# copac::safety: the stimulation envelope, on its own so that the deployable controller can use
# it without the rest of the core.
add_library(copac_safety STATIC safety/stim_envelope.cc)
add_library(copac::safety ALIAS copac_safety)
target_include_directories(copac_safety PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(copac_safety PRIVATE -Wall -Wextra)

# copac::search: the pure, header-only part of the gradient stimulation search
# (copac/screened_ascent.h), shared by copac::core and copac::controller.
add_library(copac_search INTERFACE)
add_library(copac::search ALIAS copac_search)
target_include_directories(copac_search INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(copac_search INTERFACE Eigen3::Eigen)

# copac::controller: the allocation-free decision step for a stimulator (cpp/controller).
add_subdirectory(controller)

if(COPAC_CONTROLLER_ONLY)
  return()
endif()

# copac::core: everything that runs per step or per gradient update. No Python here.
add_library(copac_core STATIC
  copac/brain_model.cc
  copac/cem_search.cc
  copac/copac_agent.cc
  copac/coprocessor.cc
  copac/gradient_search.cc
  copac/grid_search.cc
  copac/inverse_model_policy.cc
  copac/lbfgs_search.cc
  copac/lm_fit.cc
  copac/mbar_setup.cc
  copac/mbpo_model.cc
  copac/mbpo_stimulation_policy.cc
  copac/online_protocol.cc
  copac/oracle_policy.cc
  copac/planning_oracle.cc
  copac/policy_checkpoint.cc
  copac/recurrent_oracle.cc
  copac/q_calibration.cc
  copac/sac_stimulation_policy.cc
  copac/stim_objective.cc
  copac/stim_search_registry.cc
  copac/stimulated_brain.cc
  copac/termination.cc
  nn/activation.cc
  nn/mlp.cc
  nn/adam.cc
  nn/binary_io.cc
  nn/gemm.cc
  nn/gaussian_ensemble.cc
  brain/brain_registry.cc
  brain/brain_spec.cc
  brain/electrodes.cc
  brain/lesion.cc
  brain/mlp_brain.cc
  brain/modular_rnn.cc
  brain/mrnn_brain.cc
  base/random.cc
  rl/replay_buffer.cc
  rl/gaussian_policy.cc
  rl/cql.cc
  rl/actor_critic.cc
  rl/critic.cc
  rl/cql_loss.cc
  rl/offline_dataset.cc
  rl/sac.cc
  rl/sac_trainer.cc
  rl/twin_worker.cc
  sim/task.cc
  sim/mujoco_guard.cc
  sim/mujoco_task.cc
  sim/registry.cc
  sim/tasks/pendulum.cc
  sim/tasks/inverted_double_pendulum.cc
  sim/tasks/reacher.cc
  sim/tasks/swimmer.cc
  sim/tasks/myo_task.cc
  sim/tasks/myo_elbow_pose.cc
  sim/tasks/myo_hand_reach.cc
)
add_library(copac::core ALIAS copac_core)
target_include_directories(copac_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Ceres (docs/design.md): L-BFGS for the analysis stimulation search and Levenberg-Marquardt for
# the optional f_hat fitter
target_link_libraries(copac_core PUBLIC copac_safety copac_search Eigen3::Eigen mujoco::mujoco Threads::Threads
                      Ceres::ceres)
target_compile_options(copac_core PRIVATE -Wall -Wextra)
# Eigen's matrix product takes its packing buffers (up to ~kc x 512 floats at our widths) from
# the stack below this limit and from the heap above it; 2 MiB keeps every product at the
# the sizes of docs/spec.md off the heap, so forward and backward passes do not allocate.
target_compile_definitions(copac_core PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=2097152)
if(COPAC_USE_OPENBLAS)
  target_compile_definitions(copac_core PRIVATE COPAC_USE_OPENBLAS)
  target_link_libraries(copac_core PUBLIC ${BLAS_LIBRARIES})
endif()
if(COPAC_NATIVE)
  target_compile_options(copac_core PUBLIC -march=native)
endif()

# copac::render: offscreen frames of the MuJoCo tasks. Apart from the core so that nothing on the
# per-step path needs GL; libEGL is opened at run time (only its headers are needed to build).
find_path(COPAC_EGL_INCLUDE_DIR EGL/egl.h REQUIRED DOC "EGL headers (Debian: libegl-dev)")
add_library(copac_render STATIC
  render/egl_context.cc
  render/mujoco_renderer.cc
)
add_library(copac::render ALIAS copac_render)
target_include_directories(copac_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${COPAC_EGL_INCLUDE_DIR})
target_link_libraries(copac_render PUBLIC mujoco::mujoco ${CMAKE_DL_LIBS})
target_compile_options(copac_render PRIVATE -Wall -Wextra)

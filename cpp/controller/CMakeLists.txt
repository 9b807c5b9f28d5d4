# copac::controller links Eigen (header-only) and copac::safety, nothing else: no MuJoCo, no
# BLAS, no Python, no training code (tests/cpp/controller/check_link.cmake checks the binaries).
add_library(copac_controller STATIC
  controller.cc
  dense_kernel.cc
  fixed_mlp.cc
  fixed_objective.cc
  model_file.cc
)
add_library(copac::controller ALIAS copac_controller)
target_include_directories(copac_controller PUBLIC ${PROJECT_SOURCE_DIR}/cpp)
target_link_libraries(copac_controller PUBLIC copac_search copac_safety Eigen3::Eigen)
# The compiler proves the controller's own code throws nothing; failures are status codes.
target_compile_options(copac_controller PRIVATE -Wall -Wextra -fno-exceptions)
# The same limit as copac::core (the products' packing buffers on the stack, not the heap);
# one value for every Eigen user in a binary keeps Eigen's inline functions identical.
target_compile_definitions(copac_controller PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=2097152)
if(COPAC_NATIVE)
  target_compile_options(copac_controller PUBLIC -march=native)
endif()

find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core module.cc bind_nn.cc bind_sim.cc bind_rl.cc)
target_link_libraries(_core PRIVATE copac::core)
install(TARGETS _core DESTINATION copac_cpp)

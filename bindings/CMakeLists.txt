find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.12 CONFIG REQUIRED)

pybind11_add_module(_core module.cc bind_nn.cc bind_sim.cc bind_rl.cc bind_copac.cc bind_agent.cc bind_oracle.cc
                     bind_mbpo.cc bind_cql.cc bind_render.cc python_task.cc settings_dict.cc)
target_link_libraries(_core PRIVATE copac::core copac::render)
install(TARGETS _core DESTINATION copac_cpp)
# the trained networks that ship with the package (world SAC agents, modular RNN brains)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION copac_cpp/models)

# libFuzzer targets for every loader of an untrusted file and for the stimulation envelope
# (docs/usage.md, "Fuzzing"). Built only with COPAC_BUILD_FUZZ=ON and clang; the top-level
# CMakeLists then instruments copac::core as well (-fsanitize=fuzzer-no-link,address,undefined).
set(COPAC_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

# copac_add_fuzzer(name [extra libraries]): fuzz/<name>.cc against copac::core (and the extras)
function(copac_add_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE copac::core ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${COPAC_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${COPAC_FUZZ_FLAGS})
  target_compile_definitions(${name} PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
endfunction()

copac_add_fuzzer(fuzz_checksummed_file)
copac_add_fuzzer(fuzz_mlp)
copac_add_fuzzer(fuzz_modular_rnn)
copac_add_fuzzer(fuzz_adam)
copac_add_fuzzer(fuzz_sac_checkpoint)
copac_add_fuzzer(fuzz_task_state)
copac_add_fuzzer(fuzz_brain_state)
copac_add_fuzzer(fuzz_envelope)
copac_add_fuzzer(fuzz_policy_state)
copac_add_fuzzer(fuzz_mbar_state)
copac_add_fuzzer(fuzz_controller_model copac::controller)

# writes the seed corpus (one directory per target) from the packaged models and from small
# runs saved the way a checkpoint is: make_seed_corpus <output dir>
add_executable(make_seed_corpus make_seed_corpus.cc)
target_link_libraries(make_seed_corpus PRIVATE copac::core)
target_include_directories(make_seed_corpus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(make_seed_corpus PRIVATE -fsanitize=address,undefined)
target_link_options(make_seed_corpus PRIVATE -fsanitize=address,undefined)
target_compile_definitions(make_seed_corpus PRIVATE COPAC_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")

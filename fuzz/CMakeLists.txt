# libFuzzer targets, one per parser a user's file reaches (docs/fuzzing.md). Built with TIPGRASP_FUZZ (clang;
# the parsers' files carry -fsanitize=fuzzer-no-link, so their branches guide the fuzzer: tipgrasp_fuzzed_sources). Each is
# also a ctest entry that runs TIPGRASP_FUZZ_RUNS inputs, mutated from its seed corpus (fuzz/corpus/<target>)
# with a fixed seed; bench/fuzz.py runs them for millions.
find_package(SQLite3 REQUIRED)
set(TIPGRASP_FUZZ_RUNS 3000 CACHE STRING "Inputs each fuzz target runs as a ctest entry")

# `cmake --build --preset fuzz` builds this target: every fuzzer and the seed writer, nothing else.
add_custom_target(fuzzers)

# tipgrasp_add_fuzzer(<target> LIBS ...): fuzz/targets/<target>.cpp as fuzz_<target>.
function(tipgrasp_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} targets/${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS} tipgrasp_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers fuzz_${name})
  target_compile_definitions(fuzz_${name} PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")
  add_test(NAME Fuzz.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/found/${name}
                   ${TIPGRASP_FUZZ_RUNS})
  set_tests_properties(Fuzz.${name} PROPERTIES TIMEOUT 600)
endfunction()

tipgrasp_add_fuzzer(cloud_file LIBS tipgrasp::perception)
tipgrasp_add_fuzzer(mesh_file LIBS tipgrasp::grasping)
tipgrasp_add_fuzzer(hand_urdf LIBS tipgrasp::kinematics)
tipgrasp_add_fuzzer(contacts_json LIBS tipgrasp::cli_planning)
tipgrasp_add_fuzzer(cell_file LIBS tipgrasp::kinematics)
tipgrasp_add_fuzzer(recording LIBS tipgrasp::perception)
tipgrasp_add_fuzzer(model_blob LIBS tipgrasp::learning)
tipgrasp_add_fuzzer(memory_database LIBS tipgrasp::learning SQLite::SQLite3)
tipgrasp_add_fuzzer(service_request LIBS tipgrasp_service_requests)

# The learned-model seeds' writer (not a fuzzer): fuzz_write_model_seeds DIR, then make_seeds.py --models DIR.
add_executable(fuzz_write_model_seeds write_model_seeds.cpp)
target_link_libraries(fuzz_write_model_seeds PRIVATE tipgrasp::learning tipgrasp_warnings)
target_compile_definitions(fuzz_write_model_seeds PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")
add_dependencies(fuzzers fuzz_write_model_seeds)

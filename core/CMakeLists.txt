add_library(tipgrasp_core
  src/error.cpp
  src/types.cpp
  src/grasp_code.cpp
  src/rng.cpp
  src/random_geometry.cpp
  src/json.cpp
  src/file_io.cpp)
add_library(tipgrasp::core ALIAS tipgrasp_core)
target_include_directories(tipgrasp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE tipgrasp_warnings)
tipgrasp_precompile(tipgrasp_core)
tipgrasp_fuzzed_sources(src/json.cpp)

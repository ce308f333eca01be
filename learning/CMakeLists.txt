find_package(nanoflann REQUIRED)
find_package(TBB REQUIRED)
find_package(SQLite3 REQUIRED)

add_library(tipgrasp_learning
  src/kdtree_heuristic.cpp
  src/gaussian_mixture.cpp
  src/regression_forest.cpp
  src/regression_forest_format.cpp
  src/forest_training.cpp
  src/forest_heuristic.cpp
  src/forest_heuristic_format.cpp
  src/memory.cpp
  src/dreaming.cpp
  src/rstar_planner.cpp
  src/planning_session.cpp
  src/many_grasps.cpp)
add_library(tipgrasp::learning ALIAS tipgrasp_learning)
target_include_directories(tipgrasp_learning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_learning
  PUBLIC tipgrasp::grasping tipgrasp::kinematics tipgrasp::core
  PRIVATE nanoflann::nanoflann TBB::tbb SQLite::SQLite3 tipgrasp_warnings)
tipgrasp_fuzzed_sources(src/memory.cpp src/regression_forest_format.cpp src/forest_heuristic_format.cpp)

tipgrasp_precompile(tipgrasp_learning)

# The README's C++ example, built with everything else so that it cannot rot; tests/ runs it once.
add_executable(plan_grasp plan_grasp.cpp)
target_link_libraries(plan_grasp PRIVATE tipgrasp::learning tipgrasp::grasping tipgrasp_warnings)

# docs/service.md's client of `tipgrasp serve`, with the library the service uses (cpp-httplib).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(service_client service_client.cpp)
target_link_libraries(service_client PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json tipgrasp_warnings)

add_executable(suspflow-init suspflow_init.cpp)
target_link_libraries(suspflow-init PRIVATE suspflow_packing CLI11::CLI11)

add_library(suspflow_run_app STATIC run_app.cpp)
target_link_libraries(suspflow_run_app PUBLIC suspflow_simulation CLI11::CLI11)
# --version names the release and the build it came from.
target_compile_definitions(suspflow_run_app PRIVATE SUSPFLOW_VERSION="${PROJECT_VERSION}"
    SUSPFLOW_BUILD="${CMAKE_BUILD_TYPE} build, ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")

add_executable(suspflow-shear suspflow_shear.cpp)
target_link_libraries(suspflow-shear PRIVATE suspflow_run_app)
add_executable(suspflow-extension suspflow_extension.cpp)
target_link_libraries(suspflow-extension PRIVATE suspflow_run_app)
add_executable(suspflow-mixed suspflow_mixed.cpp)
target_link_libraries(suspflow-mixed PRIVATE suspflow_run_app)

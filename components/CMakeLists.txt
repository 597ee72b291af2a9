# Plain data only: struct-of-arrays components, Eigen and std.
add_library(suspflow_components INTERFACE)
target_include_directories(suspflow_components INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_components INTERFACE Eigen3::Eigen)

# Random packings of a scene's generator: the starting configurations of runs without a file.
add_library(suspflow_packing packing.cpp)
target_include_directories(suspflow_packing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_packing PUBLIC suspflow_io TBB::tbb)

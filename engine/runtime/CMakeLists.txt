# The generic kernel of a step: the tbb flow graph with its access checks, the parallel
# helpers, the program interface and signals.  Nothing here knows a scene or a file.
add_library(suspflow_runtime
    interrupt.cpp
    pipeline.cpp
)
target_include_directories(suspflow_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_runtime PUBLIC suspflow_model TBB::tbb)

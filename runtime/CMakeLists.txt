# The step pipeline and the run loop: outputs, feedback, checkpoints, signals and state checks.
add_library(suspflow_runtime
    interrupt.cpp
    pipeline.cpp
    run.cpp
    state_checks.cpp
    world_setup.cpp
)
target_include_directories(suspflow_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_runtime PUBLIC suspflow_packing suspflow_io suspflow_model TBB::tbb)

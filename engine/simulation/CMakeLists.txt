# A simulation from a scene: the World at t = 0, the step program of the scene's choices,
# the run loop with its outputs, feedback, checkpoints and state checks.
add_library(suspflow_simulation
    extension.cpp
    particle_loads.cpp
    program.cpp
    run.cpp
    simulation.cpp
    state_checks.cpp
    world_setup.cpp
)
target_include_directories(suspflow_simulation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_simulation PUBLIC suspflow_systems suspflow_packing suspflow_io suspflow_runtime)

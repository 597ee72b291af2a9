add_library(suspflow_systems
    brownian_force.cpp
    brownian_stress.cpp
    contacts.cpp
    deform.cpp
    integrate.cpp
    lubrication.cpp
    microstructure.cpp
    neighbours.cpp
    pair_update.cpp
    repulsion.cpp
    rolling_resistance.cpp
    rolling_update.cpp
    schedule.cpp
    shared/block_incomplete_cholesky.cpp
    shared/block_jacobi.cpp
    shared/column_stresslet.cpp
    shared/solution_velocities.cpp
    stick_slip.cpp
    solve.cpp
    rate_control.cpp
    stress.cpp
)
target_include_directories(suspflow_systems PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_systems PUBLIC suspflow_runtime suspflow_model PRIVATE CHOLMOD::CHOLMOD)

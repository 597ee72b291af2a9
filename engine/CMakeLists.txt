add_library(suspflow_engine
    cell_geometry.cpp
    configuration.cpp
    file_io.cpp
    flow_setup.cpp
    packing.cpp
    pipeline.cpp
    checkpoint.cpp
    interrupt.cpp
    run.cpp
    run_configuration.cpp
    run_lock.cpp
    state_checks.cpp
    run_output.cpp
    microstructure_output.cpp
    scene.cpp
    scene_parser.cpp
    stiffness_feedback.cpp
    stiffness_table.cpp
    toml_text_check.cpp
    units.cpp
    world_setup.cpp
)
target_include_directories(suspflow_engine PUBLIC ${PROJECT_SOURCE_DIR})
# summary.json names the build that wrote it (the project's version).
set_source_files_properties(run_output.cpp PROPERTIES COMPILE_DEFINITIONS SUSPFLOW_VERSION="${PROJECT_VERSION}")
target_link_libraries(suspflow_engine PUBLIC suspflow_components TBB::tbb
    PRIVATE tomlplusplus::tomlplusplus)

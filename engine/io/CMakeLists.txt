# What a run reads and writes: scenes, configurations, checkpoints and run outputs.
add_library(suspflow_io
    checkpoint.cpp
    configuration.cpp
    file_io.cpp
    gsd_file.cpp
    gsd_snapshot.cpp
    microstructure_output.cpp
    run_configuration.cpp
    run_lock.cpp
    run_output.cpp
    scene.cpp
    scene_parser.cpp
    scene_schema.cpp
    stiffness_table.cpp
    toml_text_check.cpp
)
target_include_directories(suspflow_io PUBLIC ${PROJECT_SOURCE_DIR})
# summary.json names the build that wrote it (the project's version).
set_source_files_properties(run_output.cpp PROPERTIES COMPILE_DEFINITIONS SUSPFLOW_VERSION="${PROJECT_VERSION}")
target_link_libraries(suspflow_io PUBLIC suspflow_model PRIVATE tomlplusplus::tomlplusplus)

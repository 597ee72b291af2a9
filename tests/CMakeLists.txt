include(GoogleTest)

# One gtest binary per layer keeps link time low; tests mirror the source tree.
function(suspflow_test_binary name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE suspflow_systems GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_definitions(${name} PRIVATE
        SUSPFLOW_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/reference"
        SUSPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

suspflow_test_binary(engine_tests
    engine/cell_geometry_test.cpp
    engine/configuration_test.cpp
    engine/packing_test.cpp
    engine/pipeline_test.cpp
    engine/response_functions_test.cpp
    engine/scene_parser_test.cpp
)

suspflow_test_binary(systems_tests
    systems/affine_motion_test.cpp
    systems/neighbours_test.cpp
    systems/reference_steps_test.cpp
    systems/reference_t0_test.cpp
    systems/repulsion_law_test.cpp
    systems/resistance_functions_test.cpp
)

# The physics laws and their parameters, units, the flow decomposition and the cell geometry.
add_library(suspflow_model
    cell_geometry.cpp
    flow_setup.cpp
    laws.cpp
    stiffness.cpp
    units.cpp
)
target_include_directories(suspflow_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_model PUBLIC suspflow_components Random123::Random123)

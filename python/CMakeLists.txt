# suspflow._core (pybind11) and the package around it, assembled in ${PROJECT_BINARY_DIR}/python:
# PYTHONPATH=build/python imports it, and `pip install build/python` installs it with the engine.
pybind11_add_module(suspflow_core MODULE core.cpp)
set_target_properties(suspflow_core PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/suspflow)
target_link_libraries(suspflow_core PRIVATE suspflow_simulation)

file(GLOB package_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/suspflow/*.py)
set(package_stamp ${PROJECT_BINARY_DIR}/python/package.stamp)
add_custom_command(OUTPUT ${package_stamp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/python/suspflow
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${package_sources} ${PROJECT_BINARY_DIR}/python/suspflow
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml ${PROJECT_BINARY_DIR}/python
    COMMAND ${CMAKE_COMMAND} -E touch ${package_stamp}
    DEPENDS ${package_sources} ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml
    COMMENT "the suspflow package in build/python")
add_custom_target(suspflow_package ALL DEPENDS ${package_stamp})

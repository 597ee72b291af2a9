# suspflow._core (pybind11) and the package around it, laid out in the build tree as
# ${PROJECT_BINARY_DIR}/python/suspflow so that PYTHONPATH=build/python imports it.
pybind11_add_module(suspflow_core MODULE core.cpp)
set_target_properties(suspflow_core PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/suspflow)
target_link_libraries(suspflow_core PRIVATE suspflow_systems)
configure_file(suspflow/__init__.py ${PROJECT_BINARY_DIR}/python/suspflow/__init__.py COPYONLY)

add_executable(suspflow-init suspflow_init.cpp)
target_link_libraries(suspflow-init PRIVATE suspflow_engine CLI11::CLI11)

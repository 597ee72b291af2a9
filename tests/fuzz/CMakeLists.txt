# libFuzzer targets for the scene parser and the configuration reader (scripts/fuzz.sh):
# clang only, in a build folder of their own (build-fuzz), never part of the default build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SUSPFLOW_FUZZ needs clang: CXX=clang++-14 (scripts/fuzz.sh sets it)")
endif()

# -O1 on top of the Debug flags: fast enough for 10^5 runs, asserts (Eigen's too) kept.
set(suspflow_sanitizers address,undefined)
set(suspflow_fuzz_options -O1 -fno-omit-frame-pointer -fno-sanitize-recover=all)

# The two parsers compiled again with coverage and the sanitizers; toml++ header-only, so
# that its parser is instrumented too (the installed shared library is not).
add_library(suspflow_fuzz_parsers STATIC
    ${PROJECT_SOURCE_DIR}/engine/io/scene_parser.cpp
    ${PROJECT_SOURCE_DIR}/engine/io/configuration.cpp
    ${PROJECT_SOURCE_DIR}/engine/io/toml_text_check.cpp
    ${PROJECT_SOURCE_DIR}/engine/io/stiffness_table.cpp
    ${PROJECT_SOURCE_DIR}/engine/io/scene.cpp
    ${PROJECT_SOURCE_DIR}/engine/model/laws.cpp
    ${PROJECT_SOURCE_DIR}/engine/model/stiffness.cpp
)
target_include_directories(suspflow_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(suspflow_fuzz_parsers PUBLIC suspflow_components)
# toml++'s internal asserts off, as in the shipped library (built with NDEBUG by GCC, where
# they are no-ops): 3.3 asserts on some malformed input it then rejects cleanly ("[[[1]]]",
# upstream pull request 301).  Its __builtin_unreachable stays, and UBSan reports it.
target_compile_definitions(suspflow_fuzz_parsers PRIVATE TOML_HEADER_ONLY=1)
target_compile_options(suspflow_fuzz_parsers PRIVATE "-DTOML_ASSERT(expr)=static_cast<void>(0)")
target_compile_options(suspflow_fuzz_parsers PUBLIC ${suspflow_fuzz_options}
    -fsanitize=fuzzer-no-link,${suspflow_sanitizers})
target_link_options(suspflow_fuzz_parsers PUBLIC -fsanitize=${suspflow_sanitizers})

foreach(target fuzz_scene fuzz_configuration)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE suspflow_fuzz_parsers)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

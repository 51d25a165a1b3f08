cmake_minimum_required(VERSION 3.25)
project(skullcut VERSION 0.1.0 LANGUAGES C CXX)

# skullcut: a workbench for planning craniofacial surgery. Layout and contracts: ../shared/DESIGN.md.
# Dependencies point one way: app -> {cut, haptic} -> engine.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release, Debug, RelWithDebInfo, Sanitize)" FORCE)
endif()

option(SKULLCUT_BUILD_TESTS "Build the GoogleTest suites and register them with CTest" ON)
option(SKULLCUT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SKULLCUT_FUZZ "Build libFuzzer targets for every loader (needs clang)" OFF)
option(SKULLCUT_WERROR "Treat warnings as errors" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings on for our own targets only (imported Debian packages are SYSTEM includes).
add_library(skullcut_warnings INTERFACE)
target_compile_options(skullcut_warnings INTERFACE -Wall -Wextra -Wshadow $<$<BOOL:${SKULLCUT_WERROR}>:-Werror>)

# A sanitize build type: ASan + UBSan, asserts on.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer" CACHE STRING "" FORCE)
set(CMAKE_C_FLAGS_SANITIZE "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer" CACHE STRING "" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "" FORCE)

# Included, not added as a subdirectory: imported targets must be visible to every folder.
include(third_party/dependencies.cmake)

# Where the app and the tests find shaders, plans and the phantom.
set(SKULLCUT_ASSETS_DIR ${CMAKE_SOURCE_DIR}/assets)

add_subdirectory(engine)
add_subdirectory(cut)
add_subdirectory(haptic)
add_subdirectory(app)

if(SKULLCUT_BUILD_TESTS OR SKULLCUT_BUILD_BENCHMARKS OR SKULLCUT_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()

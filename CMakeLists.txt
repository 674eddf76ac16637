cmake_minimum_required(VERSION 3.25)
project(mountscreen VERSION 0.1.0 DESCRIPTION "Requirement screening for powertrain mount setups" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOUNTSCREEN_WERROR "Treat compiler warnings as errors" OFF)
option(MOUNTSCREEN_BUILD_TESTS "Build the test suite" ON)
option(MOUNTSCREEN_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MOUNTSCREEN_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(MOUNTSCREEN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOUNTSCREEN_BUILD_REPORT
  "Build the HTML report (--report); needs Node.js and the npm packages of scripts/install-report-web.sh" ON)
option(MOUNTSCREEN_STATIC_PROGRAM
  "Link the screen program statically (starts ~4 ms sooner: no dynamic loading of 13 libraries)" OFF)
if(MOUNTSCREEN_STATIC_PROGRAM AND MOUNTSCREEN_SANITIZE)
  message(FATAL_ERROR "MOUNTSCREEN_STATIC_PROGRAM and MOUNTSCREEN_SANITIZE exclude each other "
                      "(the sanitizer runtimes are shared libraries)")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(MountscreenOptions)

# Every dependency comes from a Debian 12 package; nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(pegtl 3.2 REQUIRED)

# The Python module (python/, docs/python.md): built when pybind11 is found (Debian
# pybind11-dev). A Python extension is a shared object, so every engine library it
# links is compiled position-independent (-fPIC); -fno-semantic-interposition keeps
# calls between the engine's own functions as direct (and inlinable) as in -fPIE code,
# so the `screen` program's scan runs the same instructions (docs/python.md, "Build").
# Not with the sanitizers: the host `python3` would need their runtimes preloaded.
option(MOUNTSCREEN_BUILD_PYTHON "Build the Python module when pybind11 is found" ON)
set(MOUNTSCREEN_PYTHON OFF)
if(MOUNTSCREEN_BUILD_PYTHON AND NOT MOUNTSCREEN_SANITIZE)
  # The Debian interpreter, for which python3-numpy and python3-pybind11 are installed,
  # unless -DPYTHON_EXECUTABLE names another Python 3.
  if(NOT PYTHON_EXECUTABLE)
    find_program(PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  endif()
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    set(MOUNTSCREEN_PYTHON ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    add_compile_options(-fno-semantic-interposition)
  else()
    message(STATUS "pybind11 not found (Debian pybind11-dev python3-pybind11): "
                   "the Python module and its tests are skipped")
  endif()
endif()

# How fmt and toml++ are linked, said once. Debian ships both as shared libraries
# only. fmt is used in its compiled mode everywhere (no translation unit compiles its
# implementation, as the header-only mode makes each of them do); a static program
# links that implementation compiled once (cmake/fmt/format.cc). toml++, included by
# one library, uses its header-only form there.
add_library(mountscreen_fmt INTERFACE)
add_library(mountscreen_toml INTERFACE)
if(MOUNTSCREEN_STATIC_PROGRAM)
  add_library(mountscreen_fmt_static STATIC cmake/fmt/format.cc)
  get_target_property(MOUNTSCREEN_FMT_INCLUDE fmt::fmt INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(mountscreen_fmt_static SYSTEM PUBLIC ${MOUNTSCREEN_FMT_INCLUDE})
  target_link_libraries(mountscreen_fmt INTERFACE mountscreen_fmt_static)
  get_target_property(MOUNTSCREEN_TOML_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(mountscreen_toml SYSTEM INTERFACE ${MOUNTSCREEN_TOML_INCLUDE})
  target_compile_definitions(mountscreen_toml INTERFACE TOML_HEADER_ONLY=1)
else()
  target_link_libraries(mountscreen_fmt INTERFACE fmt::fmt)
  target_link_libraries(mountscreen_toml INTERFACE tomlplusplus::tomlplusplus)
endif()

# grammar links engine/diag; target names resolve at generation, so the order is free.
add_subdirectory(grammar)
add_subdirectory(engine)
if(MOUNTSCREEN_PYTHON)
  add_subdirectory(python)
endif()

if(MOUNTSCREEN_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(MountscreenTest)
  add_subdirectory(tests)
endif()

if(MOUNTSCREEN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

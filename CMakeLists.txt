cmake_minimum_required(VERSION 3.18...3.31)
project(uqdrill_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC solver/src/rod.cpp solver/src/loads.cpp
  solver/src/integrator.cpp solver/src/block_tridiagonal.cpp solver/src/bindings.cpp)
target_include_directories(_core PRIVATE solver/src)
# -fno-math-errno: sqrt inline without its errno branch (the core never reads errno; the
# values are the same)
target_compile_options(_core PRIVATE -O3 -fno-math-errno -Wall -Wextra)
target_compile_definitions(_core PRIVATE UQDRILL_BUILD_INFO="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE}")
install(TARGETS _core LIBRARY DESTINATION uqdrill/simulation)

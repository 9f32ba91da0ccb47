# Build of the compiled SPH core sph_ext._core (driven by scikit-build-core from pyproject.toml).
cmake_minimum_required(VERSION 3.18)
project(sph_ext LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_DIR)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
    OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _pb_rc)
endif()
find_package(pybind11 CONFIG REQUIRED)
find_package(OpenMP REQUIRED)

pybind11_add_module(_core
  bindings/module.cpp
  bindings/export_kernels.cpp
  bindings/export_neighbors.cpp
  bindings/export_materials.cpp
  bindings/export_solver.cpp)
target_include_directories(_core PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/include" "${CMAKE_CURRENT_SOURCE_DIR}/bindings")
target_link_libraries(_core PRIVATE OpenMP::OpenMP_CXX)

# Portable optimisation: x86-64-v2 (SSE4.2/POPCNT) runs on every CI machine; never -march=native.
set(SPH_ARCH_FLAGS "-march=x86-64-v2" CACHE STRING "architecture flags for the SPH core")
# -fno-math-errno -fno-trapping-math change no floating-point value (no reassociation; x86-64-v2
# has no FMA to contract into): they let the compiler vectorise the kernel loop of the pair pass
# (std::sqrt without the errno branch, selects instead of branches).  The scalar pair pass gains
# nothing from AVX2 (measured), so the portable level stays; the cluster pass
# (include/sph/cluster_pass.hpp) compiles its row function for AVX2 + FMA and AVX-512VL through
# GCC target attributes and picks one at run time.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(_core PRIVATE $<$<CONFIG:Release>:-O3> ${SPH_ARCH_FLAGS} -fno-math-errno -fno-trapping-math
                         -Wall -Wextra -Wno-unused-parameter -Wno-psabi)
endif()

install(TARGETS _core LIBRARY DESTINATION sph_ext)

cmake_minimum_required(VERSION 3.22)
project(tvmmp VERSION 0.1.0 LANGUAGES CXX)

option(BUILD_TESTING "Build the GoogleTest suite" ON)
option(BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TVMMP_WERROR "Treat compiler warnings as errors" OFF)
option(TVMMP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TVMMP_PYTHON "Build the tvmmp Python module (pybind11; not with the sanitizers)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The static libraries are linked into the Python module too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ---- dependencies (all from Debian 12 packages; see scripts/install-deps.sh)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Qhull REQUIRED)
find_package(ompl REQUIRED)
find_package(fcl REQUIRED)
find_package(ccd REQUIRED)
find_package(NLopt REQUIRED)
find_package(assimp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(Threads REQUIRED)
find_package(mujoco REQUIRED)  # Debian: libmujoco-dev (2.2.2)

# GLPK ships no CMake config: find its header and library and wrap them in a target.
find_path(GLPK_INCLUDE_DIR glpk.h)
find_library(GLPK_LIBRARY NAMES glpk)
if(NOT GLPK_INCLUDE_DIR OR NOT GLPK_LIBRARY)
  message(FATAL_ERROR "GLPK not found: install libglpk-dev (scripts/install-deps.sh)")
endif()
add_library(GLPK::glpk UNKNOWN IMPORTED)
set_target_properties(GLPK::glpk PROPERTIES IMPORTED_LOCATION "${GLPK_LIBRARY}"
                                            INTERFACE_INCLUDE_DIRECTORIES "${GLPK_INCLUDE_DIR}")

# OMPL's config exposes variables, not targets.
add_library(tvmmp_ompl INTERFACE)
target_include_directories(tvmmp_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(tvmmp_ompl INTERFACE ${OMPL_LIBRARIES})
add_library(tvmmp::ompl ALIAS tvmmp_ompl)

# ---- warnings, sanitizers
add_library(tvmmp_warnings INTERFACE)
target_compile_options(tvmmp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                $<$<BOOL:${TVMMP_WERROR}>:-Werror>)
if(TVMMP_SANITIZE)
  # -O1: ASan's recommended level (the planner's tests take minutes at -O0). Eigen turns its own
  # aligned allocator on under ASan, while Debian's OMPL, built without it, frees Eigen memory
  # that our inline Eigen code allocated: tell Eigen that malloc aligns (glibc on x86-64 does).
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # GCC's maybe-uninitialized analysis gives false positives inside Eigen at -O1 with the
  # sanitizers; the Release build keeps the warning (and -Werror).
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(metric)
add_subdirectory(geometry)
add_subdirectory(planner)
add_subdirectory(apps)
if(TVMMP_PYTHON AND NOT TVMMP_SANITIZE)
  # Debian's python3 (its NumPy, pytest and matplotlib are Debian packages), not another
  # interpreter earlier on PATH.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  add_subdirectory(apps/python)
endif()

# ---- installation: headers, static libraries, the tools, configs and meshes, and a CMake
# package (find_package(tvmmp) -> tvmmp::metric, tvmmp::metric_io, tvmmp::geometry,
# tvmmp::planner, tvmmp::sim; tvmmp_DATA_DIR: the shipped configs/ and meshes/)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(tvmmp_ompl PROPERTIES EXPORT_NAME ompl)
install(TARGETS tvmmp_metric tvmmp_metric_io tvmmp_geometry tvmmp_planner tvmmp_sim tvmmp_ompl EXPORT tvmmpTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY metric/include/ geometry/include/ planner/include/ planner/sim/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS tvmmp plan-grasp simulate-grasp reproduce-paper hand-info mesh-info RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY configs meshes DESTINATION ${CMAKE_INSTALL_DATADIR}/tvmmp)
install(EXPORT tvmmpTargets NAMESPACE tvmmp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tvmmp)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/tvmmpConfig.cmake [=[
# tvmmp's CMake package: find_package(tvmmp) gives tvmmp::metric (TVMMP, TVMP), tvmmp::metric_io
# (instance files), tvmmp::geometry (meshes, collision, hands), tvmmp::planner (plan-grasp's
# engine) and tvmmp::sim (grasps in MuJoCo), and tvmmp_DATA_DIR, the folder with the shipped
# configs/ and meshes/. The libraries
# are static: their dependencies (all Debian packages) are found here for the final link.
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.3 NO_MODULE)
find_dependency(yaml-cpp)
find_dependency(Qhull)
find_dependency(ompl)
find_dependency(fcl)
find_dependency(ccd)
find_dependency(NLopt)
find_dependency(assimp)
find_dependency(urdfdom)
find_dependency(console_bridge)
find_dependency(Threads)
find_dependency(mujoco)
if(NOT TARGET GLPK::glpk)
  find_path(GLPK_INCLUDE_DIR glpk.h)
  find_library(GLPK_LIBRARY NAMES glpk)
  if(NOT GLPK_INCLUDE_DIR OR NOT GLPK_LIBRARY)
    set(tvmmp_FOUND FALSE)
    set(tvmmp_NOT_FOUND_MESSAGE "GLPK not found (Debian: libglpk-dev)")
    return()
  endif()
  add_library(GLPK::glpk UNKNOWN IMPORTED)
  set_target_properties(GLPK::glpk PROPERTIES IMPORTED_LOCATION "${GLPK_LIBRARY}"
                                              INTERFACE_INCLUDE_DIRECTORIES "${GLPK_INCLUDE_DIR}")
endif()
include("${CMAKE_CURRENT_LIST_DIR}/tvmmpTargets.cmake")
get_filename_component(tvmmp_DATA_DIR "${CMAKE_CURRENT_LIST_DIR}/../../../share/tvmmp" ABSOLUTE)
]=])
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tvmmpConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tvmmpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/tvmmpConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tvmmp)
install(FILES LICENSE README.md metric/spec.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/tvmmp)

if(BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/benchmarks)
endif()

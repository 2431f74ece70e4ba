# The `tvmmp` Python module: pybind11 (Debian's pybind11-dev) against Debian's python3, whose
# NumPy (python3-numpy) it uses. In the build tree: PYTHONPATH=<build>/python; installed into
# TVMMP_PYTHON_INSTALL_DIR (default <prefix>/lib/python3.X/dist-packages, on Debian python3's path).
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_tvmmp MODULE NO_EXTRAS tvmmp_module.cpp)
target_include_directories(_tvmmp PRIVATE ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(_tvmmp PRIVATE tvmmp::planner tvmmp::sim tvmmp::metric_io tvmmp_warnings)
include(GNUInstallDirs)
target_compile_definitions(_tvmmp PRIVATE TVMMP_DATA_DIR="${PROJECT_SOURCE_DIR}"
  TVMMP_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/tvmmp" TVMMP_BUILD_DIR="${PROJECT_BINARY_DIR}")
set(TVMMP_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(_tvmmp PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TVMMP_PYTHON_DIR}/tvmmp)
add_custom_command(TARGET _tvmmp POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/tvmmp/__init__.py ${TVMMP_PYTHON_DIR}/tvmmp/__init__.py)

# Relative to the install prefix: Debian's python3 searches <prefix>/lib/python3.X/dist-packages
# for /usr and /usr/local (another Python: set its site-packages here).
set(TVMMP_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "where cmake --install puts the tvmmp Python package (relative: under the prefix)")
install(TARGETS _tvmmp LIBRARY DESTINATION ${TVMMP_PYTHON_INSTALL_DIR}/tvmmp)
install(FILES tvmmp/__init__.py DESTINATION ${TVMMP_PYTHON_INSTALL_DIR}/tvmmp)

include(GoogleTest)
add_executable(metric_tests
  metric/operating_range_test.cpp
  metric/analytic_test.cpp
  metric/property_test.cpp
  metric/instance_io_test.cpp
  metric/examples_test.cpp
  metric/polytope_test.cpp
  metric/point_grid_test.cpp
  metric/sensitivity_test.cpp
  metric/friction_margin_test.cpp)
target_include_directories(metric_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(metric_tests PRIVATE tvmmp::metric_io GTest::gtest_main Threads::Threads tvmmp_warnings)
target_compile_definitions(metric_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(metric_tests DISCOVERY_TIMEOUT 60)

add_executable(dependency_tests dependency_test.cpp)
target_link_libraries(dependency_tests PRIVATE tvmmp::ompl fcl ccd NLopt::nlopt assimp::assimp
                      Qhull::qhullcpp Qhull::qhull_r yaml-cpp GLPK::glpk GTest::gtest_main)
gtest_discover_tests(dependency_tests DISCOVERY_TIMEOUT 60)

# The command line: exit codes and output of the tvmmp tool.
# No raw yaml-cpp access outside the typed readers (metric/include/tvmmp/yaml_fields.h).
add_test(NAME source.typed_yaml COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/typed_yaml_test.sh ${PROJECT_SOURCE_DIR})
add_test(NAME cli.tvmmp COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
         $<TARGET_FILE:tvmmp> ${PROJECT_SOURCE_DIR})

add_executable(make_paper_instance support/make_paper_instance.cpp)
target_include_directories(make_paper_instance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(make_paper_instance PRIVATE tvmmp::metric_io tvmmp_warnings)

add_executable(geometry_tests geometry/mesh_test.cpp geometry/surface_test.cpp geometry/collision_test.cpp
  geometry/actuator_test.cpp geometry/hand_test.cpp geometry/grasp_builder_test.cpp geometry/shape_mesh_test.cpp geometry/simplify_test.cpp
  geometry/contact_geometry_test.cpp geometry/coupled_joints_test.cpp geometry/hand_inference_test.cpp)
target_include_directories(geometry_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(geometry_tests PRIVATE tvmmp::geometry tvmmp::metric_io GLPK::glpk GTest::gtest_main tvmmp_warnings)
target_compile_definitions(geometry_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(geometry_tests DISCOVERY_TIMEOUT 60)
add_test(NAME cli.mesh_info COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_mesh_info_test.sh
         $<TARGET_FILE:mesh-info> ${PROJECT_SOURCE_DIR})

# The paper's examples (apps/paper_cases) and the reproduce-paper tool.
add_executable(paper_tests apps/paper_cases_test.cpp apps/json_writer_test.cpp)
target_include_directories(paper_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(paper_tests PRIVATE tvmmp_paper GTest::gtest_main tvmmp_warnings)
target_compile_definitions(paper_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(paper_tests DISCOVERY_TIMEOUT 60)
add_test(NAME cli.reproduce_paper COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_reproduce_paper_test.sh
         $<TARGET_FILE:reproduce-paper> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.hand_info COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_hand_info_test.sh
         $<TARGET_FILE:hand-info> ${PROJECT_SOURCE_DIR})

# The planner (plan-grasp's engine) and the plan-grasp tool.
add_executable(planner_tests planner/planner_test.cpp)
target_include_directories(planner_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(planner_tests PRIVATE tvmmp::planner tvmmp::ompl GTest::gtest_main tvmmp_warnings)
target_compile_definitions(planner_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# One process: the ball-lift suite plans once and checks the result from every side.
add_test(NAME planner_tests COMMAND planner_tests)
# The planner's stages on their own, through its internal headers.
add_executable(planner_stage_tests planner/stages_test.cpp)
target_include_directories(planner_stage_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/planner/src)
target_link_libraries(planner_stage_tests PRIVATE tvmmp::planner tvmmp::ompl GTest::gtest_main tvmmp_warnings)
target_compile_definitions(planner_stage_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME planner_stage_tests COMMAND planner_stage_tests)
# The fingertip contact model: its parts and the nearest one.
add_executable(tip_tests planner/tip_test.cpp)
target_link_libraries(tip_tests PRIVATE tvmmp::planner GTest::gtest_main tvmmp_warnings)
target_compile_definitions(tip_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME tip_tests COMMAND tip_tests)
# The shipped hands that plan, as bare URDF and as YAML (one process: eight plans).
add_executable(hands_tests planner/hands_test.cpp)
target_include_directories(hands_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hands_tests PRIVATE tvmmp::planner tvmmp::metric_io GTest::gtest_main tvmmp_warnings)
target_compile_definitions(hands_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME hands_tests COMMAND hands_tests)
add_test(NAME cli.plan_grasp COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_plan_grasp_test.sh
         $<TARGET_FILE:plan-grasp> $<TARGET_FILE:tvmmp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli.dense_scan COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_dense_scan_test.sh ${PROJECT_BINARY_DIR}/apps)
add_test(NAME cli.plan_grasp_batch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_plan_grasp_batch_test.sh
         $<TARGET_FILE:plan-grasp> ${PROJECT_SOURCE_DIR})
# planner/README.md's Slurm job-array example on a one-node cluster started by the test (skipped,
# with the reason, where Slurm cannot start; .ci/run sets TVMMP_REQUIRE_SLURM=1).
add_test(NAME cli.slurm_batch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_slurm_batch_test.sh
         ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.slurm_batch PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# Fuzz suite (tests/fuzz): generated mutations of every input format through the library's
# loaders (this program, run under the sanitizers too), and checked-in hostile files through the
# command-line tools (cli.fuzz_corpus: exit 2, one line naming the file, nothing written).
add_executable(fuzz_tests fuzz/loaders_fuzz_test.cpp)
target_link_libraries(fuzz_tests PRIVATE tvmmp::planner tvmmp::metric_io GTest::gtest_main tvmmp_warnings)
target_compile_definitions(fuzz_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME fuzz_tests COMMAND fuzz_tests)
# A loader that hangs on a mutated file fails here instead of stalling CI.
set_tests_properties(fuzz_tests PROPERTIES TIMEOUT 600
                     ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/lsan.supp:print_suppressions=0")
add_test(NAME cli.fuzz_corpus COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/cli_corpus_test.sh ${PROJECT_BINARY_DIR}/apps ${PROJECT_SOURCE_DIR})

# The installed CMake package and a project that uses it (not under the sanitizers: the
# consumer is built with the system's default flags).
if(NOT TVMMP_SANITIZE)
  add_test(NAME package.consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
endif()

# The MuJoCo simulation of planned grasps (planner/sim).
add_executable(sim_tests sim/simulate_test.cpp sim/contact_accuracy_test.cpp)
target_include_directories(sim_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sim_tests PRIVATE tvmmp::sim mujoco::mujoco GTest::gtest_main tvmmp_warnings)
target_compile_definitions(sim_tests PRIVATE TVMMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# One process: the ball-lift suite plans once and simulates it in every variation.
add_test(NAME sim_tests COMMAND sim_tests)
add_test(NAME cli.simulate_grasp COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_simulate_grasp_test.sh
         $<TARGET_FILE:plan-grasp> $<TARGET_FILE:simulate-grasp> ${PROJECT_SOURCE_DIR})

# End-to-end runs (the command-line tools, MuJoCo) are labelled "integration": .ci/run runs them
# in the release build only; the sanitizer build runs every other test (the library's own).
set_tests_properties(hands_tests cli.plan_grasp cli.dense_scan cli.plan_grasp_batch cli.slurm_batch sim_tests cli.simulate_grasp PROPERTIES LABELS integration)

# The Python module (apps/python): pytest on Debian's python3, against the build tree's package
# and tools. One ctest test per file.
if(TARGET _tvmmp)
  foreach(suite metric planner examples)
    add_test(NAME python_${suite}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
    set_tests_properties(python_${suite} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${TVMMP_PYTHON_DIR};TVMMP_BIN=${PROJECT_BINARY_DIR}/apps;TVMMP_SOURCE=${PROJECT_SOURCE_DIR}"
      LABELS python)
  endforeach()
  # Their timing comparisons (two threads against two calls in a row) need the machine to themselves.
  set_tests_properties(python_metric python_planner PROPERTIES RUN_SERIAL TRUE)
endif()

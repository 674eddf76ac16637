# MPI tests (label `mpi`): `screen` under `mpirun --oversubscribe -n 1|2|3` against the
# same command in one process (check-mpi.mjs: DuckDB reads the parts; the JSON of
# screen, compare and tune). Skipped, with a message, where mpirun, screen-mpi or
# node is absent. mpirun refuses to run as root without OMPI_ALLOW_RUN_AS_ROOT and
# OMPI_ALLOW_RUN_AS_ROOT_CONFIRM, which the script sets.
find_program(MOUNTSCREEN_MPIRUN mpirun)
find_program(MOUNTSCREEN_NODE node)

# The CPU set (label `cpuset`; check-cpuset.mjs reads /proc while `screen generate`
# runs): a process under `taskset -c C` or in a cgroup with a quota of one CPU computes
# on one thread; under `mpirun --bind-to core -n 2` (label `mpi` too) each rank's
# threads keep to its own core. Each case about 5 to 15 s; one at a time, since they
# count the threads that compute.
if(MOUNTSCREEN_NODE)
  foreach(case taskset cgroup-quota)
    add_test(NAME cpuset.${case}
      COMMAND ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check-cpuset.mjs $<TARGET_FILE:screen> none
        ${CMAKE_CURRENT_BINARY_DIR}/out ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(cpuset.${case} PROPERTIES LABELS cpuset TIMEOUT 120 RUN_SERIAL TRUE
      SKIP_REGULAR_EXPRESSION "SKIP:")
  endforeach()
endif()
if(NOT MOUNTSCREEN_MPIRUN OR NOT TARGET screen-mpi OR NOT MOUNTSCREEN_NODE)
  add_test(NAME mpi.skipped
    COMMAND ${CMAKE_COMMAND} -E echo "SKIP: the MPI tests need mpirun and Open MPI's headers (scripts/install-deps.sh installs openmpi-bin and libopenmpi-dev) and node")
  set_tests_properties(mpi.skipped PROPERTIES LABELS mpi SKIP_REGULAR_EXPRESSION "SKIP:")
  return()
endif()
foreach(case parts generate-1 generate-2 generate-3 screen-1 screen-2 screen-3 fail-rank fail-part)
  add_test(NAME mpi.${case}
    COMMAND ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check-mpi.mjs $<TARGET_FILE:screen> ${MOUNTSCREEN_MPIRUN}
      ${CMAKE_CURRENT_BINARY_DIR}/out ${PROJECT_SOURCE_DIR} ${case})
  # Several ranks of 2 cores each: one case at a time.
  # DuckDB comes from tests/interop/node_modules (the interop tests' fixture checks it).
  set_tests_properties(mpi.${case} PROPERTIES LABELS mpi TIMEOUT 300 RUN_SERIAL TRUE
    FIXTURES_REQUIRED interop_npm)
endforeach()
add_test(NAME mpi.bind-to-core
  COMMAND ${MOUNTSCREEN_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check-cpuset.mjs $<TARGET_FILE:screen> ${MOUNTSCREEN_MPIRUN}
    ${CMAKE_CURRENT_BINARY_DIR}/out ${PROJECT_SOURCE_DIR} bind-to-core)
set_tests_properties(mpi.bind-to-core PROPERTIES LABELS "mpi;cpuset" TIMEOUT 180 RUN_SERIAL TRUE
  SKIP_REGULAR_EXPRESSION "SKIP:")

# srun on a one-node Slurm that scripts/check-srun.sh brings up and tears down (label
# `slurm`, about 10-20 s): opt-in, since it needs root, installs Slurm and munge when
# missing and starts daemons: -DMOUNTSCREEN_SLURM_TESTS=ON.
option(MOUNTSCREEN_SLURM_TESTS "Test srun on a one-node Slurm started for the test (root)" OFF)
if(MOUNTSCREEN_SLURM_TESTS)
  add_test(NAME slurm.srun COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-srun.sh
    ${CMAKE_BINARY_DIR})
  set_tests_properties(slurm.srun PROPERTIES LABELS slurm TIMEOUT 600 RUN_SERIAL TRUE)
else()
  add_test(NAME slurm.skipped
    COMMAND ${CMAKE_COMMAND} -E echo "SKIP: srun is tested with -DMOUNTSCREEN_SLURM_TESTS=ON (needs root; scripts/check-srun.sh starts a one-node Slurm)")
  set_tests_properties(slurm.skipped PROPERTIES LABELS slurm SKIP_REGULAR_EXPRESSION "SKIP:")
endif()

# ironflight_qp: sparse convex QP solver (interior point on SuiteSparse LDL/AMD).
find_path(IRONFLIGHT_SUITESPARSE_INCLUDE_DIR ldl.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(IRONFLIGHT_LDL_LIBRARY ldl REQUIRED)
find_library(IRONFLIGHT_AMD_LIBRARY amd REQUIRED)
find_library(IRONFLIGHT_CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(IRONFLIGHT_SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)

ironflight_add_library(qp
  SOURCES src/qp_solver.cpp src/qp_validate.cpp src/qp_setup.cpp src/qp_scaling.cpp src/qp_kkt.cpp
          src/qp_residuals.cpp src/qp_infeasibility.cpp src/qp_interior_point.cpp src/qp_polish.cpp
          src/kkt_ldl.cpp src/qp_io.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS ${IRONFLIGHT_LDL_LIBRARY} ${IRONFLIGHT_CHOLMOD_LIBRARY} ${IRONFLIGHT_AMD_LIBRARY} ${IRONFLIGHT_SUITESPARSECONFIG_LIBRARY})
target_include_directories(ironflight_qp PRIVATE ${IRONFLIGHT_SUITESPARSE_INCLUDE_DIR})

ironflight_add_test(test_qp_solver
  SOURCES test/test_qp_solver.cpp
  LIBS ironflight_qp
  LABEL fast)

ironflight_add_test(test_qp_infeasible
  SOURCES test/test_qp_infeasible.cpp
  LIBS ironflight_qp
  LABEL fast)

# Many random problems (feasible, badly scaled, infeasible): a few seconds.
ironflight_add_test(test_qp_stress
  SOURCES test/test_qp_stress.cpp
  LIBS ironflight_qp
  LABEL integration
  TIMEOUT 120)

ironflight_add_program(qp_solve SOURCES tools/qp_solve.cpp LIBS ironflight_qp)

# Also runs qp_solve (exit codes, output format): build it with the test.
ironflight_add_test(test_qp_io
  SOURCES test/test_qp_io.cpp
  LIBS ironflight_qp
  LABEL fast)
add_dependencies(test_qp_io qp_solve)

# MPC-like benchmark: prints qp_mpc_like_* figures (see docs/qp.md).
ironflight_add_program(bench_qp SOURCES bench/bench_qp.cpp LIBS ironflight_qp)

# balins_solver: Lie-group maths, manifolds, parameter blocks, factors, losses,
# numeric Jacobians, Hessian assembly, LM, Schur, linear solvers, marginalization.
# Knows nothing about IMUs or LiDARs.
add_library(balins_solver
  lie.cpp
  loss.cpp
  manifold.cpp
  numeric_jacobian.cpp
  parameter_block.cpp
  problem.cpp
  block_matrix.cpp
  normal_equations.cpp
  linear_solver.cpp
  levenberg_marquardt.cpp
  solver_summary.cpp
  marginalization.cpp
  pseudo_inverse.cpp
  thread_pool.cpp
)
target_include_directories(balins_solver PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(balins_solver PUBLIC Eigen3::Eigen Threads::Threads PRIVATE balins_warnings)
if(BALINS_WITH_CHOLMOD)
  target_link_libraries(balins_solver PRIVATE CHOLMOD::CHOLMOD)
  target_compile_definitions(balins_solver PUBLIC BALINS_WITH_CHOLMOD=1)
endif()

# IMU tests: noise/units/input checks, mechanization and preintegration
# accuracy on analytic trajectories, the factor's Jacobians, Monte-Carlo
# covariance consistency, static initialization. imu_sim.h is test support
# (IMU samples from a closed-form trajectory).
balins_add_test(test_imu
  SOURCES
    test_imu_input.cpp
    test_mechanization.cpp
    test_preintegration.cpp
    test_preintegration_factor.cpp
    test_static_init.cpp
  LIBS balins_imu)

# Monte-Carlo covariance check: 500 x 200-step preintegrations (~1 s Release).
balins_add_test(test_imu_monte_carlo
  SOURCES
    test_preintegration_mc.cpp
  LIBS balins_imu)

# The same executable with 4000 realizations (~5 s Release), registered again
# as test_imu_monte_carlo_long:<case> and labelled slow (not registered under
# the sanitizers, like every SLOW test). The test spec only gives CTest's
# generated file a name of its own.
if(NOT BALINS_SANITIZE)
  catch_discover_tests(test_imu_monte_carlo TEST_PREFIX "test_imu_monte_carlo_long:"
    TEST_SPEC "[monte_carlo]" TEST_LIST test_imu_monte_carlo_long_TESTS
    PROPERTIES TIMEOUT 900 LABELS slow ENVIRONMENT BALINS_MC_RUNS=4000)
endif()

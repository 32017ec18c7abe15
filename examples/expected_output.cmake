# The examples and what each prints when it works: checked by their tests here
# (examples/CMakeLists.txt) and by the installed package's consumer, which builds them as a
# user does (tests/consumer/run.cmake; the CI's path: scripts/test.sh builds them only there).
set(TFC_EXAMPLES closed_loop mimo_lqr kalman_consistency)
set(TFC_EXAMPLE_closed_loop_OUTPUT "settling time \\(2 %\\) [0-9]")
set(TFC_EXAMPLE_mimo_lqr_OUTPUT "agree to 1e-8")
set(TFC_EXAMPLE_kalman_consistency_OUTPUT "tuned filter: NEES in its band at 9[0-9.]* % of the ticks")

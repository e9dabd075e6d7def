# Benchmarks (BENCHMARKS.md): cmfm_bench times Model building, assembly and the modal solve of a
# 3D tube lattice and a finely meshed tube loop; compare_scipy.py checks the frequencies and the
# timing against SciPy on the exported matrices; run_benchmarks.sh runs every case.
add_executable(cmfm_bench cmfm_bench.cpp)
# SuiteSparse directly too: the --breakdown option reads CHOLMOD's statistics.
target_link_libraries(cmfm_bench PRIVATE cmfm::cmfm SuiteSparse::SuiteSparse)
target_compile_options(cmfm_bench PRIVATE ${cmfm_warnings})

# Loading and discretising a model file of about 1e6 DOFs (issue: under 2 s).
add_executable(load_bench load_bench.cpp)
target_link_libraries(load_bench PRIVATE cmfm::cmfm)
target_compile_options(load_bench PRIVATE ${cmfm_warnings})

# Coriolis modes against undamped modes, the sparse check and a 100-step flow sweep (issue 4).
add_executable(coriolis_bench coriolis_bench.cpp)
target_link_libraries(coriolis_bench PRIVATE cmfm::cmfm)
target_compile_options(coriolis_bench PRIVATE ${cmfm_warnings})

# Reduced state space of a 1e5-DOF model and a 2 x 6 frequency response at 1e4 frequencies (issue 5).
add_executable(state_space_bench state_space_bench.cpp)
target_link_libraries(state_space_bench PRIVATE cmfm::cmfm)
target_compile_options(state_space_bench PRIVATE ${cmfm_warnings})

# The Ch. 3 evaluation of cmfm-control and one closed-loop frequency response against python-control
# (issue 6; bench/compare_control_frf.py).
add_executable(control_bench control_bench.cpp)
target_link_libraries(control_bench PRIVATE cmfm::cmfm)
target_compile_options(control_bench PRIVATE ${cmfm_warnings})

# FxLMS adaptive feed-forward, 2 references x 3 actuators x 1 error, 15 weights at 10 kHz (issue 6).
add_executable(fxlms_bench fxlms_bench.cpp)
target_link_libraries(fxlms_bench PRIVATE cmfm::control)
target_compile_options(fxlms_bench PRIVATE ${cmfm_warnings})

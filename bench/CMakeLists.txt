# bench/: Google Benchmark programs (issue 7, "Speed"). Built with the `bench` preset:
#   cmake --preset bench && cmake --build --preset bench && build/bench/bench/sph_bench
# bench/scaling.sh runs them together with the real program on the cavity at 40^2..240^2.
# (bench/render_frame.cpp is built from render/CMakeLists.txt as sph_render_frame_bench.)
find_package(benchmark REQUIRED)

# The particle work and a whole Solver<2>::step() on the cavity, per call and per particle.
add_executable(sph_bench bench_sph.cpp)
target_link_libraries(sph_bench PRIVATE sph_sim benchmark::benchmark sph_warnings)

# The auxiliary-mesh Poisson solvers (back-substitution, refactor, PCG, CHOLMOD variants).
add_executable(sph_bench_poisson bench_poisson.cpp)
target_link_libraries(sph_bench_poisson PRIVATE sph_aux_mesh benchmark::benchmark sph_warnings)

# Whole steps with the particles' memory order scrambled (renumbering by cell, kernel branches).
add_executable(sph_bench_order bench_order.cpp)
target_link_libraries(sph_bench_order PRIVATE sph_sim sph_warnings)

# Tests that run the driver: bitwise reproducibility across threads and ranks, the deck reference.
# Each has a TIMEOUT of its own, well above its usual time, so that a hang fails in minutes and not
# at CTest's default 1500 s.
set(compare ${CMAKE_CURRENT_SOURCE_DIR}/scripts/compare_runs.sh)
set(mpi_launch "${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe")
# Threads unbound: the driver tests mostly run one thread per process side by side with other
# tests, and bound single threads all sit on the first core (tests/CMakeLists.txt). One thread
# unless a run asks for more (--threads): Kokkos would take every core, and such a run beside
# another test oversubscribes the machine (decks_in_inputs_are_accepted: 164 s in the suite, 21 s alone).
set(test_env "OMP_NUM_THREADS=1;OMP_PROC_BIND=false;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;ASAN_OPTIONS=detect_leaks=0")
set(deck_bitwise_tube ${CMAKE_CURRENT_SOURCE_DIR}/decks/bitwise_tube.yaml)
set(deck_bitwise_box ${CMAKE_CURRENT_SOURCE_DIR}/decks/bitwise_box.yaml)
set(deck_membrane_bitwise ${PROJECT_SOURCE_DIR}/inputs/membrane_bitwise.yaml)
set(deck_bitwise_cells ${CMAKE_CURRENT_SOURCE_DIR}/decks/bitwise_cells.yaml)
foreach(scene bitwise_tube bitwise_box membrane_bitwise bitwise_cells)
  set(deck ${deck_${scene}})
  add_test(NAME ${scene}_threads_1_vs_2
           COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck} ${CMAKE_CURRENT_BINARY_DIR}/out/${scene}_t
                   "" "--threads 1" "" "--threads 2")
  set_tests_properties(${scene}_threads_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
  add_test(NAME ${scene}_ranks_1_vs_2
           COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck} ${CMAKE_CURRENT_BINARY_DIR}/out/${scene}_r
                   "" "--threads 1" "${mpi_launch}" "--threads 1")
  set_tests_properties(${scene}_ranks_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
endforeach()

# docs/parameters.md must be what `hemoscale deck-reference` prints (regenerate it when this fails).
add_test(NAME deck_reference_is_current
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:hemoscale> -DDOC=${PROJECT_SOURCE_DIR}/docs/parameters.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_reference.cmake)
set_tests_properties(deck_reference_is_current PROPERTIES TIMEOUT 60 LABELS "unit" ENVIRONMENT "${test_env}")

# The checkpoint tests on two ranks (different slab splits on write and read).
if(TARGET test_checkpoint)
  hemoscale_add_test(test_checkpoint SOURCES unit/core/test_checkpoint.cpp LABELS unit RANKS 2 THREADS 1)
endif()

# Checkpoint and restart: bitwise continuation across rank counts, refusal of corrupted files.
add_test(NAME restart_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restart.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/restart_tube.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/restart "${mpi_launch}")
set_tests_properties(restart_bitwise PROPERTIES TIMEOUT 600 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")

# Particles (brownian_ld + particle_fluid): bitwise 1 vs 2 threads and 1 vs 2 ranks; on 2 ranks
# particles must have moved between the slabs (the series column particles.rank_changes > 0).
set(layout_particles_box particles.rank_changes)
set(layout_particles_tube particles.rank_changes)
foreach(scene particles_box particles_tube)
  set(deck ${PROJECT_SOURCE_DIR}/inputs/${scene}.yaml)
  add_test(NAME ${scene}_threads_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
           ${CMAKE_CURRENT_BINARY_DIR}/out/${scene}_t "" "--threads 1" "" "--threads 2")
  set_tests_properties(${scene}_threads_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
  add_test(NAME ${scene}_ranks_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
           ${CMAKE_CURRENT_BINARY_DIR}/out/${scene}_r "" "--threads 1" "${mpi_launch}" "--threads 1"
           ${layout_${scene}})
  set_tests_properties(${scene}_ranks_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
endforeach()

# Two-way coupled particles + fluid (inertial, particles crossing slabs): the same restart checks,
# bitwise continuation 2 -> 1 and 1 -> 2 ranks included.
add_test(NAME restart_particles_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restart.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/restart_particles.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/restart_particles "${mpi_launch}")
set_tests_properties(restart_particles_bitwise PROPERTIES TIMEOUT 600 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")

# SlabDecomposition's gathers, variable exchange and vector sum on two ranks.
if(TARGET test_decomposition)
  hemoscale_add_test(test_decomposition SOURCES unit/core/test_decomposition.cpp LABELS unit RANKS 2 THREADS 1)
endif()

# Radial analysis (issue 7): the run writes its result files, `analyze` reproduces them from the
# snapshots; in-run results bitwise for 1 vs 2 threads and 1 vs 2 ranks (state hash of the samples).
add_test(NAME radial_run_and_analyze
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/radial_run_analyze.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/radial_tube.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/radial_analyze)
set_tests_properties(radial_run_and_analyze PROPERTIES TIMEOUT 300 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
set(deck ${CMAKE_CURRENT_SOURCE_DIR}/decks/radial_tube.yaml)
add_test(NAME radial_tube_threads_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
         ${CMAKE_CURRENT_BINARY_DIR}/out/radial_tube_t "" "--threads 1" "" "--threads 2")
set_tests_properties(radial_tube_threads_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
add_test(NAME radial_tube_ranks_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
         ${CMAKE_CURRENT_BINARY_DIR}/out/radial_tube_r "" "--threads 1" "${mpi_launch}" "--threads 1"
         particles.rank_changes)
set_tests_properties(radial_tube_ranks_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# The tube statistics with cells and the fluid (issue 16): the same samples (state hash of `radial`)
# for 1 vs 2 threads and 1 vs 2 ranks (the fluid's planes gathered by global index).
set(deck ${CMAKE_CURRENT_SOURCE_DIR}/decks/tube_stats_cells.yaml)
add_test(NAME tube_stats_threads_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
         ${CMAKE_CURRENT_BINARY_DIR}/out/tube_stats_t "" "--threads 1" "" "--threads 2")
set_tests_properties(tube_stats_threads_1_vs_2 PROPERTIES TIMEOUT 120 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
add_test(NAME tube_stats_ranks_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
         ${CMAKE_CURRENT_BINARY_DIR}/out/tube_stats_r "" "--threads 1" "${mpi_launch}" "--threads 1"
         particles.rank_changes)
set_tests_properties(tube_stats_ranks_1_vs_2 PROPERTIES TIMEOUT 120 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# A coupled cell across the periodic end: 1 rank (both sides of the wrap on one slab) against 2.
add_test(NAME cells_periodic_end_ranks_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale>
         ${CMAKE_CURRENT_SOURCE_DIR}/decks/cells_periodic_end.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/cells_periodic_end_r
         "" "--threads 1" "${mpi_launch}" "--threads 1")
set_tests_properties(cells_periodic_end_ranks_1_vs_2 PROPERTIES TIMEOUT 120 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# The radial analysis checkpoints its samples: continued runs (1 and 2 ranks, odd and even steps)
# end with the uninterrupted run's state hash of `radial` (~50 s).
# `hemoscale analyze` recomputes the cells' tube statistics from the saved snapshots (issue 16).
add_test(NAME tube_stats_run_and_analyze COMMAND ${PROJECT_SOURCE_DIR}/tests/scripts/tube_stats_analyze.sh
         $<TARGET_FILE:hemoscale> ${CMAKE_CURRENT_SOURCE_DIR}/decks/tube_stats_cells.yaml
         ${CMAKE_CURRENT_BINARY_DIR}/out/tube_stats_analyze)
set_tests_properties(tube_stats_run_and_analyze PROPERTIES TIMEOUT 120 LABELS "verification" ENVIRONMENT "${test_env}")
add_test(NAME restart_tube_stats_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restart.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/restart_tube_stats.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/restart_tube_stats "${mpi_launch}")
set_tests_properties(restart_tube_stats_bitwise PROPERTIES TIMEOUT 300 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# Particles split over 2 ranks gathered by id: the same samples as replicated ones.
if(TARGET test_radial_module)
  hemoscale_add_test(test_radial_module SOURCES unit/radial_analysis/test_radial_module.cpp LABELS unit RANKS 2 THREADS 1)
endif()
# The tube scene builder (docs/scenes.md): `run` packs the cells first (random insertion, growth with
# contact), then runs from the packed file; same seed -> the same bits on 1 and 2 threads.
add_test(NAME pack_tube_threads_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale>
         ${CMAKE_CURRENT_SOURCE_DIR}/decks/pack_tube.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/pack_tube_t
         "" "--threads 1" "" "--threads 2")
set_tests_properties(pack_tube_threads_1_vs_2 PROPERTIES TIMEOUT 120 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
add_test(NAME pack_tube_ranks_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale>
         ${CMAKE_CURRENT_SOURCE_DIR}/decks/pack_tube.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/pack_tube_r
         "" "--threads 1" "${mpi_launch}" "--threads 1")
set_tests_properties(pack_tube_ranks_1_vs_2 PROPERTIES TIMEOUT 120 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# Interpolated (BFL) links on 2 ranks, the capsule across the slab boundary: after an even step the
# node behind a link can be on the other rank's x-ghost plane (refilled before the links; before
# that fix the states differed).
add_test(NAME bitwise_cells_interpolated_ranks_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale>
         ${CMAKE_CURRENT_SOURCE_DIR}/decks/bitwise_cells.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/bitwise_cells_interp_r
         "" "--threads 1 --set modules.coupling.links=interpolated" "${mpi_launch}" "--threads 1 --set modules.coupling.links=interpolated")
set_tests_properties(bitwise_cells_interpolated_ranks_1_vs_2 PROPERTIES TIMEOUT 120 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# The packed tube coupled to the fluid (2 ranks): no wall link skipped, the fluid's mass kept.
add_test(NAME packed_tube_keeps_mass COMMAND ${PROJECT_SOURCE_DIR}/tests/scripts/packed_tube_mass.sh
         $<TARGET_FILE:hemoscale> ${CMAKE_CURRENT_SOURCE_DIR}/decks/packed_tube_mass.yaml
         ${CMAKE_CURRENT_BINARY_DIR}/out/packed_tube_mass "${mpi_launch}")
set_tests_properties(packed_tube_keeps_mass PROPERTIES TIMEOUT 180 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")

# Contact (contact_morse with particles, cells and walls): bitwise 1 vs 2 threads and 1 vs 2 ranks.
set(deck_contact_tube ${PROJECT_SOURCE_DIR}/inputs/contact_tube.yaml)
set(deck_contact_cells ${CMAKE_CURRENT_SOURCE_DIR}/decks/contact_cells.yaml)
# Every effect at once (issue 15): cells coupled to the fluid, particles two-way coupled, contact;
# the cells cross the slab face (cells.owner_changes > 0 on 2 ranks), their vertex queries split.
set(deck_cells_all_tube ${CMAKE_CURRENT_SOURCE_DIR}/decks/cells_all_tube.yaml)
set(layout_contact_tube particles.rank_changes)
set(layout_contact_cells particles.rank_changes,cells.owner_changes)
set(layout_cells_all_tube cells.owner_changes)
foreach(scene contact_tube contact_cells cells_all_tube)
  set(deck ${deck_${scene}})
  add_test(NAME ${scene}_threads_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
           ${CMAKE_CURRENT_BINARY_DIR}/out/${scene}_t "" "--threads 1" "" "--threads 2")
  set_tests_properties(${scene}_threads_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
  add_test(NAME ${scene}_ranks_1_vs_2 COMMAND ${compare} $<TARGET_FILE:hemoscale> ${deck}
           ${CMAKE_CURRENT_BINARY_DIR}/out/${scene}_r "" "--threads 1" "${mpi_launch}" "--threads 1"
           ${layout_${scene}})
  set_tests_properties(${scene}_ranks_1_vs_2 PROPERTIES TIMEOUT 300 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
endforeach()

# `hemoscale info` sets the modules up, so it reports numbers that need several modules: the
# contact's stability margin dt k/(2 zeta) needs the particles' friction (issue 8). By hand for
# tube_hct0: k = 2 beta^2 D_e = 2 (2e6)^2 1e7 kT(310 K) = 0.3424 N/m, zeta = 3 pi 1.2 cP 100 nm =
# 1.131e-9 kg/s, dt = 2.08e-7 s (docs/units.md): 31.49.
add_test(NAME info_reports_contact_margin COMMAND $<TARGET_FILE:hemoscale> info ${PROJECT_SOURCE_DIR}/inputs/tube_hct0.yaml)
set_tests_properties(info_reports_contact_margin PROPERTIES TIMEOUT 60 LABELS "unit" ENVIRONMENT "${test_env}"
                     PASS_REGULAR_EXPRESSION "particle_wall.explicit_ratio +31\\.5")

# resolved.yaml (every default filled in) loads back as a deck, for every module of the paper's
# tube scene; a TRT-only key that differs from its default under BGK is still refused.
add_test(NAME resolved_deck_reloads
         COMMAND sh -c "set -e; $0 run $1 --steps 2 --out $2 >/dev/null; $0 info $2/resolved.yaml >/dev/null; if $0 info $1 --set modules.fluid.magic=0.25 >/dev/null 2>&1; then echo 'magic under bgk accepted'; exit 1; fi"
                 $<TARGET_FILE:hemoscale> ${PROJECT_SOURCE_DIR}/inputs/tube_hct0.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/resolved_reload)
set_tests_properties(resolved_deck_reloads PROPERTIES TIMEOUT 300 LABELS "verification" ENVIRONMENT "${test_env}")

# Issue 13 (verification that can fail): timeouts of the split and added verification tests. The
# 80-node tube costs 16 times the 10-40-node part (25-290 s measured on the shared 2-core machine).
set_tests_properties(test_tube_convergence_80 PROPERTIES TIMEOUT 900)
set_tests_properties(test_tube_convergence PROPERTIES TIMEOUT 300) # 7 s on one thread, 88 s on 2 at load 14
set_tests_properties(test_relaxed_shape PROPERTIES TIMEOUT 300)
set_tests_properties(test_stretching_modulus test_stretching PROPERTIES TIMEOUT 300)
set_tests_properties(test_default_tube_diameters PROPERTIES TIMEOUT 300)
# 15-25 s on 2 threads at load 4 (two-layer channels run to 36 e-folds of their slowest mode)
set_tests_properties(test_viscosity_layers PROPERTIES TIMEOUT 120)
set_tests_properties(test_viscosity_field PROPERTIES TIMEOUT 60)
set_tests_properties(test_refresh_paths PROPERTIES TIMEOUT 60)

# docs/brownian.md: a particle step along x longer than a slab is a clear error (not a silent
# loss of the particle): the box deck with a 20 pN pull on 2 ranks moves 36 spacings per step.
add_test(NAME particle_step_longer_than_slab_is_an_error
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe $<TARGET_FILE:hemoscale> run
                 ${PROJECT_SOURCE_DIR}/inputs/particles_box.yaml --threads 1 --quiet
                 --out ${CMAKE_CURRENT_BINARY_DIR}/out/slab_step --set "modules.particles.external_force=[20, 0, 0]")
set_tests_properties(particle_step_longer_than_slab_is_an_error PROPERTIES LABELS "unit;mpi" PROCESSORS 2
  TIMEOUT 120 ENVIRONMENT "${test_env}"
  PASS_REGULAR_EXPRESSION "a particle moved 36\\.06[0-9]* lattice spacings along x in one \\(sub-\\)step, more than a slab of 10 planes \\(2 ranks\\); lower dt")
# One-cell membrane tests and the contact physics tests (1e3-1e4 particles) run on one thread: their
# kernels are short (a 613-vertex force evaluation, a few thousand particles),
# and on a loaded 2-core machine a 2-thread one is 5-10 times slower (docs/membrane.md, benchmark);
# (measured: the contact chi^2 test 199 s on 2 threads, 20-32 s on 1); thread independence is tested
# bitwise by membrane_bitwise_threads_1_vs_2 and contact_tube_threads_1_vs_2. The two extra default
# tubes too (64 s on one loaded thread; test_default_tube took 241 s on 2 threads at load 14).
set_tests_properties(test_relaxed_shape test_stretching test_stretching_modulus test_contact_physics
  test_default_tube_diameters PROPERTIES PROCESSORS 1
  ENVIRONMENT "OMP_NUM_THREADS=1;OMP_PROC_BIND=false;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;ASAN_OPTIONS=detect_leaks=0")
# Fluid-membrane link tests (issue 14): about 10-40 s each on 2 idle cores.
set_tests_properties(test_link_search test_link_momentum test_sheet_couette test_sheet_poiseuille test_coupled_cells PROPERTIES TIMEOUT 180)

# Every bad command-line value (steps, threads, --set form, restart path, bench options) is refused
# with its bound and how to fix it; good values run (issue 13).
add_test(NAME bad_command_line_values
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/bad_cli.sh $<TARGET_FILE:hemoscale> ${deck_bitwise_box}
                 ${CMAKE_CURRENT_BINARY_DIR}/out/bad_cli)
set_tests_properties(bad_command_line_values PROPERTIES TIMEOUT 120 LABELS "unit" ENVIRONMENT "${test_env}")

# docs/output.md against a real run: every documented file, dataset, attribute and column exists,
# every dataset written is documented (issue 13). h5py from Debian's python3.
add_test(NAME output_doc_matches_run
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_output_doc.py $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/output_files.yaml ${PROJECT_SOURCE_DIR}/docs/output.md
                 ${CMAKE_CURRENT_BINARY_DIR}/out/output_doc)
set_tests_properties(output_doc_matches_run PROPERTIES TIMEOUT 120 LABELS "unit" ENVIRONMENT "${test_env}")

# The order within a phase comes from the modules' declared accesses, not from the deck: the
# contact + particles + coupling + fluid tube deck in all 24 module orders gives the same state
# hashes; a different particle seed (negative control) gives different ones.
add_test(NAME permuted_deck_same_state
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/permuted_deck.sh $<TARGET_FILE:hemoscale>
                 ${PROJECT_SOURCE_DIR}/inputs/contact_tube.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/permuted 20)
set_tests_properties(permuted_deck_same_state PROPERTIES LABELS "verification" TIMEOUT 90 ENVIRONMENT "${test_env}")

# Issue 13 (particles): the Ahlrichs-Duenweg lattice sum vs the solver, fluctuation-dissipation in one
# two-way run, near-wall consistency. Each < ~60 s on 2 idle cores.
if(TEST test_ahlrichs_dunweg)
  set_tests_properties(test_ahlrichs_dunweg PROPERTIES TIMEOUT 240)
endif()
if(TEST test_ad_fluctuation_dissipation)
  set_tests_properties(test_ad_fluctuation_dissipation PROPERTIES TIMEOUT 900) # 4 runs of 8000 steps: 43 s idle, 256 s at load 4
endif()
if(TEST test_near_wall)
  set_tests_properties(test_near_wall PROPERTIES TIMEOUT 240)
endif()
# The core lattice-point mapping on 2 ranks: routing to the neighbour, bitwise equal to one rank.
if(TARGET test_lattice_map)
  hemoscale_add_test(test_lattice_map SOURCES unit/core/test_lattice_map.cpp LABELS unit RANKS 2 THREADS 1 TIMEOUT 120)
endif()

# Fluid-membrane coupling: checkpoint and restart of a coupled run, bitwise (issue 14).
add_test(NAME restart_cells_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restart.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/restart_cells.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/restart_cells "${mpi_launch}")
set_tests_properties(restart_cells_bitwise PROPERTIES TIMEOUT 600 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# A cytoplasm 5x as viscous (issue 14's viscosity ratio): the viscosity field follows the restored
# inside flags (control, by hand: without that, same_ranks_odd differs).
add_test(NAME restart_cells_visc_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restart.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/restart_cells_visc.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/restart_cells_visc "${mpi_launch}")
set_tests_properties(restart_cells_visc_bitwise PROPERTIES TIMEOUT 600 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
# Every effect (cells, particles, contact, both couplers): 2 -> 1 and 1 -> 2 ranks (issue 15).
add_test(NAME restart_cells_all_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restart.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/restart_cells_all.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/restart_cells_all "${mpi_launch}")
set_tests_properties(restart_cells_all_bitwise PROPERTIES TIMEOUT 600 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")
add_test(NAME restart_cells_interval_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restart.sh $<TARGET_FILE:hemoscale>
                 ${CMAKE_CURRENT_SOURCE_DIR}/decks/restart_cells_interval.yaml ${CMAKE_CURRENT_BINARY_DIR}/out/restart_cells_interval "${mpi_launch}")
set_tests_properties(restart_cells_interval_bitwise PROPERTIES TIMEOUT 600 LABELS "verification;mpi" PROCESSORS 2 ENVIRONMENT "${test_env}")

# The scene XDMF (issue 14, docs/output.md "The scene"): scene.xmf holds, per time, the fluid grid
# with the cells (and the particles), every dataset any XDMF of the run references exists with the
# stated dimensions (tools/check_output.py), the cells' vertices (um) sit at the deck's centre inside
# the fluid grid (um); negative controls: a broken reference, dimension and file are reported, and
# vertices in metres fail the overlap check. bitwise_cells: fluid + coupled cells; output_files:
# fluid + particles + cells.
add_test(NAME scene_xdmf_cells
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_scene_xdmf.py $<TARGET_FILE:hemoscale>
                 ${PROJECT_SOURCE_DIR}/tools/check_output.py ${deck_bitwise_cells} ${CMAKE_CURRENT_BINARY_DIR}/out/scene_cells
                 fields,cells 6.1,0.1,6.2 -- --steps 4 --set output.snapshots=2)
set_tests_properties(scene_xdmf_cells PROPERTIES TIMEOUT 120 LABELS "unit" ENVIRONMENT "${test_env}")
add_test(NAME scene_xdmf_particles_cells
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_scene_xdmf.py $<TARGET_FILE:hemoscale>
                 ${PROJECT_SOURCE_DIR}/tools/check_output.py ${CMAKE_CURRENT_SOURCE_DIR}/decks/output_files.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/out/scene_particles fields,particles,cells 5,0,0)
set_tests_properties(scene_xdmf_particles_cells PROPERTIES TIMEOUT 120 LABELS "unit" ENVIRONMENT "${test_env}")

# The scene XDMF of OutputWriter on two ranks (the module grids are rank 0's; every rank ends a time).
if(TARGET test_output_scene)
  hemoscale_add_test(test_output_scene SOURCES unit/core/test_output_scene.cpp LABELS unit RANKS 2 THREADS 1 TIMEOUT 60)
endif()

# `hemoscale bench cells` runs (the paper's 20 um tube with its 613-vertex cells, 2 steps, 1 repeat:
# with 162 vertices it once hid that the default cells fell under the light-vertex refusal),
# exits 0 and prints its per-phase table; a bad scene and a bad vertex count are refused, exit
# non-zero, with the known scenes or the bound.
add_test(NAME bench_cells_smoke
         COMMAND sh -c "out=$($0 bench cells hct20 --steps 2 --repeats 1 --threads 1 2>&1) || { echo \"$out\"; echo 'bench cells failed'; exit 1; }; echo \"$out\"; for row in 'phase (coupled run)' 'link search + inside flags (spread)' 'membrane forces ' 'integrate (eqn:sl2)' 'contact (Morse' 'coupled step (sum of phases)' 'M vertex evaluations/s'; do echo \"$out\" | grep -qF \"$row\" || { echo \"no row '$row'\"; exit 1; }; done"
                 $<TARGET_FILE:hemoscale>)
set_tests_properties(bench_cells_smoke PROPERTIES TIMEOUT 120 LABELS "unit" ENVIRONMENT "${test_env}")
# On 2 ranks the bench also prints each rank's MPI payload per step (drivers/mpi_bytes.cpp, PMPI
# wrappers): both rows present and non-zero for the coupled run and the fluid alone.
add_test(NAME bench_cells_smoke_np2
         COMMAND sh -c "out=$($0 -np 2 --oversubscribe $1 bench cells hct20 --steps 2 --repeats 1 --threads 1 2>&1) || { echo \"$out\"; echo 'bench cells on 2 ranks failed'; exit 1; }; echo \"$out\"; for r in 0 1; do echo \"$out\" | grep -E \"rank $r sends [1-9][0-9.]* kB per step to MPI \\(fluid alone: [1-9][0-9.]* kB\\)\" > /dev/null || { echo \"no byte count of rank $r\"; exit 1; }; done; echo \"$out\" | grep -E \"strong scaling in this run, 1 -> 2 ranks: coupled step [0-9.]+ -> [0-9.]+ ms\" > /dev/null || { echo 'no strong-scaling line'; exit 1; }"
                 ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:hemoscale>)
# Label smoke, not unit: the sanitizer build runs the unit label only, and this one sets up the
# 20-cell scene five times (36 s of Release on the ninth session's slower machine).
set_tests_properties(bench_cells_smoke_np2 PROPERTIES TIMEOUT 600 LABELS "smoke;mpi" ENVIRONMENT "${test_env}")
add_test(NAME bench_cells_bad_options
         COMMAND sh -c "for a in 'nosuch|unknown scene .nosuch. (known: both, hct20, tube25)' 'hct20 5|vertices .5. must be a whole number from 12 to 100000'; do args=\${a%%|*}; want=\${a#*|}; if out=$($0 bench cells $args --threads 1 2>&1); then echo \"bench cells $args exited 0\"; exit 1; fi; echo \"$out\" | grep -q \"$want\" || { echo \"bench cells $args: '$out' lacks '$want'\"; exit 1; }; done; echo refused"
                 $<TARGET_FILE:hemoscale>)
set_tests_properties(bench_cells_bad_options PROPERTIES TIMEOUT 60 LABELS "unit" ENVIRONMENT "${test_env}")

# Every deck in inputs/ passes `hemoscale info` (all set-up checks, no steps); negative control inside.
add_test(NAME decks_in_inputs_are_accepted
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_decks.sh $<TARGET_FILE:hemoscale> ${PROJECT_SOURCE_DIR}/inputs)
# (inputs/paper/ adds 15 decks whose set-up inserts up to 81 cells: 179 s for all at load 6)
set_tests_properties(decks_in_inputs_are_accepted PROPERTIES TIMEOUT 600 LABELS "verification" ENVIRONMENT "${test_env}")

# The red blood cell in shear (issue 14): three coupled runs of 10, 19 and 10 strain units, 860 steps
# each: 55-90 s of one core, 81-86 s wall at load 4.5, 148 s at load 7.4. A 16640-node lattice, so one
# thread, as the stability suite (two threads took 350 s at load 7: they spin at barriers); 173 s
# alone on the ninth session's slower machine (a fifth of the memory bandwidth), so a hang fails in 15 min.
set_tests_properties(test_rbc_shear PROPERTIES TIMEOUT 900 PROCESSORS 1
  ENVIRONMENT "OMP_NUM_THREADS=1;${test_env}")

# The study driver (issue 16, tools/study.py) on a tiny study (tests/decks/study_table.json: two
# particle tubes, a tube with 2 packed cells and particles among them, two RESID twins, the one of
# the cell tube starting from its packed cells; 200-300 steps):
# a finished case is skipped on resume, partial ones restart from their checkpoints and end on the
# uninterrupted runs' state hashes, SIGTERM stops the sweep with a checkpoint it resumes from,
# `figures` writes the PNGs and the table; negative controls: a bad deck fails the sweep naming the
# case and its log, a folder of other --set values, an unknown study and a missing binary are
# refused. 35 s on 2 loaded cores (one thread per case) before the second twin; 80 s on the ninth
# session's slower machine with the twin, under a concurrent test suite.
add_test(NAME study_driver_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/study_driver.sh $<TARGET_FILE:hemoscale>
                 ${PROJECT_SOURCE_DIR}/tools/study.py ${CMAKE_CURRENT_SOURCE_DIR}/decks ${CMAKE_CURRENT_BINARY_DIR}/out/study_driver)
set_tests_properties(study_driver_resume PROPERTIES TIMEOUT 300 LABELS "verification" PROCESSORS 2 ENVIRONMENT "${test_env}")
# inputs/paper/ is what tools/paper_decks.py writes (one deck per case of the paper's studies).
add_test(NAME paper_decks_are_current COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/paper_decks.py --check)
set_tests_properties(paper_decks_are_current PROPERTIES TIMEOUT 30 LABELS "unit")

include(GoogleTest)

# One gtest binary per layer keeps link time low; tests mirror the source tree.
# LONG: the binary's tests carry the label `long` and no timeout (listed in the README).
function(suspflow_test_binary name)
    cmake_parse_arguments(PARSE_ARGV 1 arg "LONG" "" "")
    add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
    target_link_libraries(${name} PRIVATE suspflow_simulation GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_definitions(${name} PRIVATE
        SUSPFLOW_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/tests/reference"
        SUSPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    if(arg_LONG)
        gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 0 LABELS long)
    else()
        gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
    endif()
endfunction()

suspflow_test_binary(engine_tests
    engine/model/cell_geometry_test.cpp
    engine/model/mixed_cell_test.cpp
    engine/model/resistance_functions_test.cpp
    engine/model/response_functions_test.cpp
    engine/model/stiffness_feedback_test.cpp
    engine/io/configuration_test.cpp
    engine/io/gsd_snapshot_test.cpp
    engine/io/scene_parser_test.cpp
    engine/io/scene_schema_test.cpp
    engine/packing/packing_test.cpp
    engine/runtime/pipeline_test.cpp
    engine/simulation/rest_run_test.cpp
    engine/simulation/smoke_run_test.cpp
    engine/simulation/stiffness_feedback_run_test.cpp
)

suspflow_test_binary(systems_tests
    systems/affine_motion_test.cpp
    systems/brownian_test.cpp
    systems/contacts_test.cpp
    systems/implicit_springs_test.cpp
    systems/stick_slip_test.cpp
    systems/pair_loop_test.cpp
    systems/solve_partial_assembly_test.cpp
    systems/contact_census_test.cpp
    systems/determinism_test.cpp
    systems/energy_balance_test.cpp
    systems/isolated_sphere_test.cpp
    systems/lubrication_cutoff_test.cpp
    systems/integrate_test.cpp
    systems/neighbours_test.cpp
    systems/skin_test.cpp
    systems/solve_test.cpp
    systems/solve_pcg_test.cpp
    systems/solve_block_jacobi_test.cpp
    systems/solve_incomplete_cholesky_test.cpp
    systems/microstructure_test.cpp
    systems/reference_steps_test.cpp
    systems/reference_t0_test.cpp
    systems/cluster_known_answer_test.cpp
    systems/stress_control_test.cpp
    systems/repulsion_law_test.cpp
    systems/rolling_test.cpp
)

# N Brownian spheres at rest against Monte Carlo (about 20 minutes on a core).  Label `long`.
suspflow_test_binary(brownian_equilibrium_tests LONG systems/brownian_equilibrium_test.cpp)

# Checkpoints, exact resume and loud, safe failures.
suspflow_test_binary(reliability_tests
    engine/simulation/checkpoint_resume_test.cpp
    engine/simulation/extension_test.cpp
    engine/simulation/run_faults_test.cpp
)

# Stability at the extremes: short runs at the edges of the parameter space,
# about 20 minutes on 2 cores (N = 32000 and 104 Kraynik-Reinelt remaps dominate).  Label `long`.
add_test(NAME extremes_matrix COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/extremes_matrix.py
    --build ${PROJECT_BINARY_DIR} --root ${PROJECT_BINARY_DIR}/runs/extremes --out ${PROJECT_BINARY_DIR}/runs/extremes/table.md)
set_tests_properties(extremes_matrix PROPERTIES LABELS long TIMEOUT 0)

# The apps under SIGINT/SIGTERM/SIGUSR1, 20 kill -9, an occupied run folder, and 1 vs 2 threads
# (>= 2000 steps per flow): outputs bitwise equal to the uninterrupted run.
# lock: a second process on a running folder is refused, a kill -9 leaves no lock; diskfull: the
# folder on a small tmpfs (skipped where no tmpfs can be mounted).
foreach(part signals kill9 refuse determinism determinism_mixed determinism_critical_load determinism_rolling lock diskfull)
    add_test(NAME app_reliability_${part}
        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reliability/app_reliability_test.py ${PROJECT_BINARY_DIR} ${part})
    set_tests_properties(app_reliability_${part} PROPERTIES LABELS reliability TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

# The paper's physics, measured: twelve N = 500 runs of strain 10 at the reference code's
# disp_max, as in docs/results.md (about 2 hours on 2 cores), each run required and the
# physics asserted within the bands of scripts/paper_table_check.py. Label `long`.
add_test(NAME paper_table COMMAND ${PROJECT_SOURCE_DIR}/scripts/paper_table.sh)
set_tests_properties(paper_table PROPERTIES LABELS long TIMEOUT 0
    ENVIRONMENT "BUILD=${PROJECT_BINARY_DIR};OUT=${PROJECT_BINARY_DIR}/runs/paper;EXTRA=--set numerics.disp_max=2e-3")

# The independent Python implementation behind the bidisperse known answers reproduces the
# three monodisperse reference files within their tolerances (about a minute; label `long`).
add_test(NAME independent_implementation_reproduces_the_monodisperse_references
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reference/independent/check_monodisperse.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/reference/independent)
set_tests_properties(independent_implementation_reproduces_the_monodisperse_references PROPERTIES LABELS long
    TIMEOUT 600 ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")

# The include direction of design.md 2 (components <- model <- io <- packing <- runtime <- systems, systems never each other).
add_test(NAME layers COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_layers.sh)
# Every World field a system's source touches is in its declared access (the pipeline's proof
# that side-by-side nodes never race rests on those declarations).
add_test(NAME declared_access_covers_the_code
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_declared_access.py ${PROJECT_SOURCE_DIR})

# The apps: bad input is one clear line and exit status 2, before anything runs.  Each test
# checks the status and the message (tests/apps/expect_exit.sh); the expect_exit_* tests show
# that a wrong status or a wrong message fails it.
set(EXPECT_EXIT ${CMAKE_CURRENT_SOURCE_DIR}/apps/expect_exit.sh)
add_test(NAME app_shear_rejects_a_negative_rate
    COMMAND ${EXPECT_EXIT} 2 "run.rate = -1 is out of range; expected"
            $<TARGET_FILE:suspflow-shear> --rate -1 --out ${PROJECT_BINARY_DIR}/app_test_never_written)
add_test(NAME app_extension_rejects_an_unknown_key
    COMMAND ${EXPECT_EXIT} 2 "unknown key physics.frction"
            $<TARGET_FILE:suspflow-extension> --set physics.frction=1 --out ${PROJECT_BINARY_DIR}/app_test_never_written)
# Usage slips are bad input too (status 2, one line); messages quote the option as typed.
add_test(NAME app_refuses_an_unknown_option_with_status_2
    COMMAND ${EXPECT_EXIT} 2 "argument was not expected: --rates .see suspflow-shear --help" $<TARGET_FILE:suspflow-shear> --rates 0.05)
add_test(NAME app_refuses_a_value_that_is_not_a_number_with_status_2
    COMMAND ${EXPECT_EXIT} 2 "Could not convert: --rate = abc" $<TARGET_FILE:suspflow-shear> --rate abc)
add_test(NAME app_names_the_option_as_typed
    COMMAND ${EXPECT_EXIT} 2 "^suspflow-shear: --rate -1: run.rate = -1 is out of range; expected rate > 0$"
            $<TARGET_FILE:suspflow-shear> --rate -1 --out ${PROJECT_BINARY_DIR}/app_test_never_written)
add_test(NAME app_refuses_retune_without_resume
    COMMAND ${EXPECT_EXIT} 2 "^suspflow-shear: --retune needs --resume$"
            $<TARGET_FILE:suspflow-shear> --retune --out ${PROJECT_BINARY_DIR}/app_test_never_written)
# The closing line's error bar has two significant figures (1.0, 0.38, 0.050; not 1 or 0.05).
add_test(NAME app_prints_the_error_bar_to_two_significant_figures
    COMMAND ${EXPECT_EXIT} 0 "kappa/eta0 = [0-9.]+ \\+- ([1-9]\\.[0-9]|0\\.0*[1-9][0-9]|[1-9][0-9]+) \\(strain 0.1,"
            $<TARGET_FILE:suspflow-shear> --strain 0.1 --set particles.generator.n=60 --set particles.generator.aspect=[1,1,1]
            --set output.snapshot_interval=0 --set output.microstructure=false --threads 1 --overwrite
            --out ${PROJECT_BINARY_DIR}/runs/app_error_bar)
# --set takes one value: a scene file after it is the scene, not a second override.
add_test(NAME app_set_leaves_a_following_scene_file_as_the_scene
    COMMAND ${EXPECT_EXIT} 0 "^.*scenes/shear.toml: scene ok \\(shear, rate 0.02, strain 1\\)"
            $<TARGET_FILE:suspflow-shear> --set particles.generator.n=100 ${PROJECT_SOURCE_DIR}/scenes/shear.toml --check
            --out ${PROJECT_BINARY_DIR}/app_test_never_written)
add_test(NAME app_prints_its_version
    COMMAND ${EXPECT_EXIT} 0 "^suspflow-extension ${PROJECT_VERSION} \\(" $<TARGET_FILE:suspflow-extension> --version)
add_test(NAME app_refuses_a_scene_of_the_other_flow
    COMMAND ${EXPECT_EXIT} 2 "run.flow = \"shear\" is another flow than this app's; run it with suspflow-shear"
            $<TARGET_FILE:suspflow-extension> ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/shear_n100.toml --check)
add_test(NAME app_check_reports_an_occupied_run_folder
    COMMAND ${EXPECT_EXIT} 2 "run folder .* exists and is not empty"
            $<TARGET_FILE:suspflow-shear> --check --out ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes)
# Mixed flows: beta3 required, in [0, 1), only for them; a cell too thin at its thinnest moment.
add_test(NAME app_mixed_requires_beta3
    COMMAND ${EXPECT_EXIT} 2 "missing required key run.beta3 .a number with 0 <= beta3 < 1." $<TARGET_FILE:suspflow-mixed> --check)
add_test(NAME app_mixed_refuses_beta3_of_one
    COMMAND ${EXPECT_EXIT} 2 "^suspflow-mixed: --beta3 1: run.beta3 = 1 is out of range; expected 0 <= beta3 < 1$"
            $<TARGET_FILE:suspflow-mixed> --beta3 1 --check)
add_test(NAME app_shear_refuses_beta3
    COMMAND ${EXPECT_EXIT} 2 "run.beta3 is for run.flow = .mixed." $<TARGET_FILE:suspflow-shear> --set run.beta3=0.5 --check)
add_test(NAME app_mixed_refuses_a_cell_too_thin_at_its_thinnest_moment
    COMMAND ${EXPECT_EXIT} 2 "the mixed cell at beta3 = 0.99 .* thin at its thinnest moment of the period, below twice the interaction range"
            $<TARGET_FILE:suspflow-mixed> --beta3 0.99 --check)
# A configuration for a mixed flow: suspflow-init --beta3 shapes it; a square one is refused.
add_test(NAME init_shapes_a_configuration_for_a_mixed_flow
    COMMAND sh -c "$<TARGET_FILE:suspflow-init> --n 300 --phi 0.5 --beta3 0.5 --overwrite --out ${CMAKE_CURRENT_BINARY_DIR}/mixed_conf.txt 2>/dev/null && $<TARGET_FILE:suspflow-mixed> --beta3 0.5 --config ${CMAKE_CURRENT_BINARY_DIR}/mixed_conf.txt --check --out ${CMAKE_CURRENT_BINARY_DIR}/mixed_never_written")
add_test(NAME app_mixed_refuses_a_configuration_of_another_shape
    COMMAND ${EXPECT_EXIT} 2 "a mixed flow at beta3 = 0.5 starts from a flow plane with Lx/Ly = 0.544741 .physics.md 3.4.; the configuration's is .* .make it with suspflow-init --beta3 0.5."
            $<TARGET_FILE:suspflow-mixed> --beta3 0.5 --config ${CMAKE_CURRENT_SOURCE_DIR}/reference/conf_N500_phi054.txt --check)
# Every shipped scene passes --check as it is and after a newcomer's first edits (small N).
add_test(NAME starter_scenes_check_as_they_are_and_at_small_n
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/starter_scenes_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/scenes)
# A run from a configuration file keeps a copy: its folder's scene.toml checks, reruns bitwise
# and resumes after the original file is gone.
add_test(NAME app_run_folder_reproduces_a_run_from_a_configuration_file
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/self_contained_run_folder_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(app_run_folder_reproduces_a_run_from_a_configuration_file PROPERTIES TIMEOUT 120
    ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")
add_test(NAME init_raises_the_default_aspect_for_a_small_n
    COMMAND ${EXPECT_EXIT} 0 "note: box .* is thinner than twice the interaction range .*; using aspect 5:5:3 instead"
            $<TARGET_FILE:suspflow-init> --n 150 --phi 0.5 --size-ratio 1.4 --overwrite
            --out ${CMAKE_CURRENT_BINARY_DIR}/init_small_n.txt)
add_test(NAME expect_exit_fails_on_status_0_with_the_message
    COMMAND sh -c "! ${EXPECT_EXIT} 2 'out of range' sh -c 'echo x is out of range; exit 0'")
add_test(NAME expect_exit_fails_on_status_2_without_the_message
    COMMAND sh -c "! ${EXPECT_EXIT} 2 'out of range' sh -c 'echo something else; exit 2'")
# The bad-input corpus (truncated, wrong types, NaN, huge N, overlaps, outside the box, binary
# junk): exit 2, one line naming the file and line, nothing written (tests/data/bad_inputs).
# Both apps share the parsing (apps/run_app.cpp), so one runs the corpus.
add_test(NAME app_shear_rejects_the_bad_input_corpus
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/bad_inputs_test.sh $<TARGET_FILE:suspflow-shear>
            ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_inputs)
set_tests_properties(app_shear_rejects_the_bad_input_corpus PROPERTIES TIMEOUT 120
    ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")
add_test(NAME app_check_refuses_a_box_thinner_than_the_interaction_range_naming_the_smallest_n
    COMMAND ${EXPECT_EXIT} 2 "is thinner than twice the interaction range.*use more particles, N >= 21"
            $<TARGET_FILE:suspflow-shear> --check --set particles.generator.n=2)
# Explicit springs at a fixed step past their stability bound: one warning line naming kt*M_t*dt.
add_test(NAME app_explicit_springs_warn_once_when_unresolved
    COMMAND sh -c "$<TARGET_FILE:suspflow-shear> --set particles.generator.n=100 --set particles.generator.aspect=[1,1,1] --strain 0.002 --set numerics.contact_integrator=explicit --set numerics.fixed_dt=1e-3 --set physics.kn=1e5 --threads 1 --out ${CMAKE_CURRENT_BINARY_DIR}/explicit_warning_run --overwrite 2>&1 | grep -c 'warning: explicit springs are unresolved: numerics.fixed_dt = 0.001 gives kt[*]M_t[*]dt = ' | grep -qx 1 && echo warned-once")
set_tests_properties(app_explicit_springs_warn_once_when_unresolved PROPERTIES PASS_REGULAR_EXPRESSION "warned-once")
add_test(NAME app_shear_prints_its_schedule
    COMMAND ${EXPECT_EXIT} 0 "solve_corrector"
            $<TARGET_FILE:suspflow-shear> --print-schedule --set particles.generator.n=100 --set particles.generator.aspect=[1,1,1])

# Workflow tools (scripts/suspflow-analyze, scripts/figures.py) on synthetic run folders.
add_test(NAME analysis_and_figures COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_analysis.py)
set_tests_properties(analysis_and_figures PROPERTIES LABELS python ENVIRONMENT MPLBACKEND=Agg)
# The half-window test of a point's averaging window on series whose halves are known.
add_test(NAME half_window_stationarity COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_stationarity.py)
set_tests_properties(half_window_stationarity PROPERTIES LABELS python)
# The package's version and dir() without the compiled engine.
add_test(NAME python_package_api COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_package_api.py)
set_tests_properties(python_package_api PROPERTIES LABELS python)
# The paper-table bands pass the recorded single-seed table and fail each injected fault.
add_test(NAME paper_table_bands_catch_their_faults
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_paper_table_check.py)
set_tests_properties(paper_table_bands_catch_their_faults PROPERTIES LABELS python)
# Snapshots in ASE (snapshots.xyz) and, through suspflow-export --gsd, in gsd.hoomd and MDAnalysis.
add_test(NAME snapshots_read_in_ase_gsd_and_mdanalysis
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_export.py ${PROJECT_BINARY_DIR})
set_tests_properties(snapshots_read_in_ase_gsd_and_mdanalysis PROPERTIES LABELS python)
# docs/outputs.md lists every file, column and key a run writes, and nothing it does not write.
add_test(NAME outputs_are_documented
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_outputs_documented.py ${PROJECT_BINARY_DIR})
set_tests_properties(outputs_are_documented PROPERTIES LABELS python)
# A stress-controlled run at the steady stress of a rate-controlled one: the same kappa, Z and
# rate within twice the combined errors (about 6 minutes on one core; label `long`).
add_test(NAME stress_control_matches_rate_control
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_stress_control_matches_rate.py ${PROJECT_BINARY_DIR})
set_tests_properties(stress_control_matches_rate_control PROPERTIES LABELS long TIMEOUT 0)
# suspflow._core from Python: bitwise the app's outputs, SceneError with the line, live read-only
# views, the GIL released, Ctrl-C with a checkpoint and a bitwise resume (docs/python.md).
if(SUSPFLOW_PYTHON)
    add_test(NAME python_binding_runs_like_the_apps
        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_python_binding.py ${PROJECT_BINARY_DIR})
    set_tests_properties(python_binding_runs_like_the_apps PROPERTIES LABELS python)
    # The engine API: arrays in, step and run mixed, extended runs, save and load, forces by origin.
    add_test(NAME python_engine_api
        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_python_engine.py ${PROJECT_BINARY_DIR})
    set_tests_properties(python_engine_api PROPERTIES LABELS python)
    # The package installs offline into a venv; its commands and engine work from there.
    add_test(NAME python_package_installs_offline
        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_package_install.py ${PROJECT_BINARY_DIR})
    set_tests_properties(python_package_installs_offline PROPERTIES LABELS python)
endif()
# summary.json's averages against a hand computation from each flow's timeseries.tsv.
add_test(NAME summary_averages_by_hand
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_summary_averages.py ${PROJECT_BINARY_DIR})
set_tests_properties(summary_averages_by_hand PROPERTIES LABELS python)
# The figures behind the paper's claims (suspflow-analyze --claims) on constructed runs.
add_test(NAME analysis_claims COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_claims.py)
set_tests_properties(analysis_claims PROPERTIES LABELS python)
# docs/results.md shows the tables its studies' archives give (scripts/refresh_results.py; each
# generated block names its archive).
add_test(NAME results_page_matches_the_archive
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/refresh_results.py --check
            ${PROJECT_SOURCE_DIR}/docs/results.md)
set_tests_properties(results_page_matches_the_archive PROPERTIES LABELS python)

# Campaigns (scripts/suspflow-campaign): expand, GNU parallel runs, resume, aggregate, the
# Slurm script; real N = 50 runs of the built apps, about 20 s.
add_test(NAME campaign_tools COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_campaign.py)
set_tests_properties(campaign_tools PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "MPLBACKEND=Agg;SUSPFLOW_BIN=${PROJECT_BINARY_DIR}/apps")
# The same on a real single-node Slurm cluster it installs and starts (root, about 1 minute).
add_test(NAME campaign_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm.sh)
set_tests_properties(campaign_slurm PROPERTIES LABELS slurm TIMEOUT 900
    ENVIRONMENT "MPLBACKEND=Agg;SUSPFLOW_BIN=${PROJECT_BINARY_DIR}/apps")

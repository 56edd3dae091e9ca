# The synthetic folder the program's tests read, written once before them (a CTest fixture). Its
# lock would let the first test write it while the others wait, but a waiting test holds one of
# ctest's slots idle: under the sanitizers, for the 80 s that writing it takes.
set(synthetic_dir ${CMAKE_CURRENT_BINARY_DIR}/synthetic)
add_test(NAME apps_synthetic_folder COMMAND motion-wae train --steps 1 --hidden 4 --latent 2 --frames 10 --batch 2
         --actions walking --synthetic-dir ${synthetic_dir} --out ${CMAKE_CURRENT_BINARY_DIR}/synthetic-fixture)
set_tests_properties(apps_synthetic_folder PROPERTIES FIXTURES_SETUP synthetic_folder LABELS apps)
mwae_test(apps_commands_test SOURCES commands_test.cpp LIBS wae_evaluation wae_model wae_pictures wae_viewer LABELS apps FIXTURES synthetic_folder)
target_compile_definitions(apps_commands_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>"
                                                   MWAE_SYNTHETIC_DIR="${synthetic_dir}"
                                                   MWAE_SUITE_MODEL_DIR="${CMAKE_CURRENT_BINARY_DIR}/commands-model")
add_dependencies(apps_commands_test motion-wae)
# Faults while training (tests/apps/faults_test.cpp); its 50-trial kill loop is a test of its own,
# label long (minutes), which neither pass of scripts/test.sh runs: `ctest -L long`.
mwae_test(apps_faults_test SOURCES faults_test.cpp LIBS wae_model LABELS apps FIXTURES synthetic_folder)
target_compile_definitions(apps_faults_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>"
                                                 MWAE_SYNTHETIC_DIR="${synthetic_dir}")
add_dependencies(apps_faults_test motion-wae)
add_test(NAME apps_kill_trials_50 COMMAND apps_faults_test --gtest_filter=Faults.KilledAtRandomMoments*)
set_tests_properties(apps_kill_trials_50 PROPERTIES LABELS long ENVIRONMENT MWAE_KILL_TRIALS=50
                     FIXTURES_REQUIRED synthetic_folder)
mwae_test(apps_flag_names_test SOURCES flag_names_test.cpp ${PROJECT_SOURCE_DIR}/apps/flag_names.cpp LABELS apps)
mwae_test(apps_train_log_test SOURCES train_log_test.cpp ${PROJECT_SOURCE_DIR}/apps/train_log.cpp LIBS nn_io LABELS apps)
# The viewer in headless Chromium (label browser). What it checks is the page, which the
# sanitizers do not see: their builds leave it out.
if(NOT MWAE_SANITIZE)
  mwae_test(apps_viewer_browser_test SOURCES viewer_browser_test.cpp LIBS wae_motion wae_pictures LABELS browser
            FIXTURES synthetic_folder)
  target_compile_definitions(apps_viewer_browser_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>"
                                                           MWAE_SYNTHETIC_DIR="${synthetic_dir}")
  add_dependencies(apps_viewer_browser_test motion-wae)
endif()
# Data-parallel training under mpirun, 2 ranks on this machine (label mpi); built with MPI only.
if(MWAE_HAVE_MPI)
  mwae_test(apps_distributed_test SOURCES distributed_test.cpp LIBS nn LABELS "apps;mpi" FIXTURES synthetic_folder)
  target_compile_definitions(apps_distributed_test PRIVATE MWAE_BINARY="$<TARGET_FILE:motion-wae>"
                                                        MWAE_SYNTHETIC_DIR="${synthetic_dir}"
                                                        MWAE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(apps_distributed_test motion-wae)
endif()

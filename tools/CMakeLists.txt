# Every tools/<name>.cpp is one installed command-line tool named <name>. The tests start
# drl_simulate, drl_simulate_depth and drl_evaluate (sanitized with DRL_SANITIZE); the others
# are exercised through their headers.
set(DRL_PROGRAMS_NOT_RUN_BY_TESTS drl_compare_3d drl_track_tilting_laser drl_traj_to_tum)
drl_add_programs()

# drl_evaluate parses its command line with CLI11 (cmake/DrlPrograms.cmake may link it for every
# program as well; linking it twice is harmless).
find_package(CLI11 CONFIG REQUIRED)
target_link_libraries(drl_evaluate PRIVATE CLI11::CLI11)
# drl_evaluate --plot runs scripts/plot_evaluation.py (matplotlib). The build tree runs the
# script in the source tree; an installed drl_evaluate looks next to itself first (the script is
# installed beside it), so the compiled-in path is only the fallback.
target_compile_definitions(drl_evaluate PRIVATE
                           DRL_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_evaluation.py")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_evaluation.py DESTINATION ${CMAKE_INSTALL_BINDIR})

# Python tools (bag conversion) are installed as they are.
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_to_dataset DESTINATION ${CMAKE_INSTALL_BINDIR}
        OPTIONAL)

# Every tools/<name>.cpp is one installed command-line tool named <name>.
drl_add_programs()
# Python tools (bag conversion) are installed as they are.
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_to_dataset DESTINATION ${CMAKE_INSTALL_BINDIR}
        OPTIONAL)

# Every examples/<name>.cpp is one installed example program named <name>.
drl_add_programs()

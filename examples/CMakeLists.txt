# Every examples/<name>.cpp is one installed example program named <name>; the .cpp files in a
# folder examples/<name>/ are more translation units of it (drl_localize: one per pipeline).
drl_add_programs()

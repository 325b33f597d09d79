#!/bin/sh
# Compiler launcher for the header check (tests/headers/CMakeLists.txt): whether a header
# compiles on its own is a question for the compiler's front end, so each unit is compiled with
# -fsyntax-only (templates are still instantiated, every diagnostic still reported) and the
# object file the build expects is an empty stamp. The precompiled header is built as usual
# (Clang's command has -emit-pch, GCC's compiles the header as c++-header into a .gch).
# Usage: syntax_only.sh <compiler> <arguments...>
output=""
previous=""
for argument in "$@"; do
  case "$argument" in
    -emit-pch | c++-header) exec "$@" ;;
  esac
  if [ "$previous" = "-o" ]; then output="$argument"; fi
  previous="$argument"
done
"$@" -fsyntax-only || exit $?
if [ -n "$output" ]; then : > "$output"; fi

# One fixed-budget fuzzing run (tests/fuzz/CMakeLists.txt): a fresh scratch corpus, so that
# libFuzzer's new inputs never land in the committed seeds and every run does the same work.
#   -DFUZZER=<executable> -DSEEDS=<seed dirs, '|'-separated> -DWORK=<scratch dir> -DRUNS=<inputs>
string(REPLACE "|" ";" seed_dirs "${SEEDS}")
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/tmp)
set(ENV{TMPDIR} ${WORK}/tmp)
execute_process(COMMAND ${FUZZER} -runs=${RUNS} -seed=1 -max_len=4096 -timeout=20
                        -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=${WORK}/
                        ${WORK}/corpus ${seed_dirs}
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  file(GLOB artifacts ${WORK}/crash-* ${WORK}/leak-* ${WORK}/timeout-* ${WORK}/oom-*)
  message(FATAL_ERROR "${FUZZER} failed (${result}); the input is saved: ${artifacts}")
endif()

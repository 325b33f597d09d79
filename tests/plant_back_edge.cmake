# Copies the headers to SCRATCH, makes core/pose.hpp include the pipeline (an include that
# points up every layer) and expects scripts/check_layers.py to fail on it, naming the line.
file(REMOVE_RECURSE ${SCRATCH})
file(COPY ${SOURCE}/include ${SOURCE}/scripts DESTINATION ${SCRATCH})
file(MAKE_DIRECTORY ${SCRATCH}/tools)
file(COPY ${SOURCE}/tools/include DESTINATION ${SCRATCH}/tools)
file(APPEND ${SCRATCH}/include/drl/core/pose.hpp "#include \"drl/pipeline/localizer.hpp\"\n")
execute_process(COMMAND ${PYTHON} ${SCRATCH}/scripts/check_layers.py ${SCRATCH}
                RESULT_VARIABLE result OUTPUT_VARIABLE output)
message("${output}")
if(result EQUAL 0)
  message(FATAL_ERROR "check_layers.py accepted core/pose.hpp including the pipeline")
endif()
if(NOT output MATCHES "core/pose.hpp:[0-9]+: 'core' includes drl/pipeline/localizer.hpp: points up a layer")
  message(FATAL_ERROR "check_layers.py failed without naming the planted include")
endif()

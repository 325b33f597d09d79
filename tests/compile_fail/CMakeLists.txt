# Compile-fail tests: each case misuses one policy; its ctest builds it and passes only when
# the build prints the static_assert message that names what is missing (the exit code is
# ignored under PASS_REGULAR_EXPRESSION; the message appears only when the assertion fails).
# GCC prints 'static assertion failed: MESSAGE', Clang 'static_assert failed due to
# requirement ... "MESSAGE"': the pattern accepts both before the message.
# The targets are EXCLUDE_FROM_ALL, so a normal build never tries them. The builds share the
# build directory, hence one at a time (RESOURCE_LOCK).
# A case's source is <name>.cpp, or SOURCE file built with DEFINITIONS (a variant of another).
function(drl_compile_fail name message)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "SOURCE" "DEFINITIONS")
  if(NOT arg_SOURCE)
    set(arg_SOURCE ${name}.cpp)
  endif()
  add_executable(drl_compile_fail_${name} EXCLUDE_FROM_ALL ${arg_SOURCE})
  target_link_libraries(drl_compile_fail_${name} PRIVATE drl::drl drl_project_options)
  target_compile_definitions(drl_compile_fail_${name} PRIVATE ${arg_DEFINITIONS})
  add_test(NAME drl_compile_fail_${name}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target drl_compile_fail_${name})
  set_tests_properties(drl_compile_fail_${name} PROPERTIES PASS_REGULAR_EXPRESSION
                                                           "static.assert(ion)? failed.*${message}"
                                                           RESOURCE_LOCK drl_build_directory)
endfunction()

drl_compile_fail(registration_without_align
                 "drl::Localizer: the Tracking policy is not a Registration")
drl_compile_fail(validator_wrong_return
                 "drl::Localizer: the Validator policy needs validate")
drl_compile_fail(point_wrong_dimension
                 "drl: the cloud's point type is not 3D"
                 SOURCE compiles.cpp DEFINITIONS CF_POINT=Eigen::Vector2f)
drl_compile_fail(cloud_without_traits
                 "drl: this type is not a cloud")
drl_compile_fail(bundle_without_tracking
                 "drl::Localizer<Policies>: the policy bundle must name Map, Preprocessor and Tracking")
drl_compile_fail(map_updater_wrong_signature
                 "drl::Localizer: the MapUpdater policy needs")

# The control: the same minimal policies, used correctly, build.
add_executable(drl_compile_fail_compiles EXCLUDE_FROM_ALL compiles.cpp)
target_link_libraries(drl_compile_fail_compiles PRIVATE drl::drl drl_project_options)
add_test(NAME drl_compile_fail_control_compiles
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target drl_compile_fail_compiles)
set_tests_properties(drl_compile_fail_control_compiles PROPERTIES RESOURCE_LOCK drl_build_directory)

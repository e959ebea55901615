# Warning flags applied to every stem target (not to third-party code).
set(STEM_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow)
if(STEM_WARNINGS_AS_ERRORS)
  list(APPEND STEM_WARNING_FLAGS -Werror)
endif()

function(stem_apply_warnings target)
  target_compile_options(${target} PRIVATE ${STEM_WARNING_FLAGS})
endfunction()

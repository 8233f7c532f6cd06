# Warning flags shared by every voxplore target.
function(voxplore_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-deprecated-copy)
endfunction()

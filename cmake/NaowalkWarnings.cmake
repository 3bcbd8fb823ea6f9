# Project code is warning-free: -Wall -Wextra -Werror on every naowalk target (not on consumers).
function(naowalk_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

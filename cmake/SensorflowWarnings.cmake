# Project code is built warning-clean; third-party headers are included as SYSTEM so that their
# warnings do not count against us.
function(sensorflow_strict_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wshadow=local -Wnon-virtual-dtor)
endfunction()

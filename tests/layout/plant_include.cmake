# Copies src/ and include/ into a scratch folder, plants `#include "sim/world/scene.hpp"` in one
# library file, and expects check_includes.cmake to fail on it naming that file.
file(REMOVE_RECURSE "${WORK_DIR}")
file(COPY "${SOURCE_DIR}/src" "${SOURCE_DIR}/include" DESTINATION "${WORK_DIR}")
file(APPEND "${WORK_DIR}/src/core/mapper.cpp" "\n#include \"sim/world/scene.hpp\"\n")
execute_process(COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${WORK_DIR} -P "${CHECK}"
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(rc EQUAL 0)
  message(FATAL_ERROR "the layout check accepted a library file that includes the simulator")
endif()
if(NOT err MATCHES "src/core/mapper.cpp: #include \"sim/world/scene.hpp\"")
  message(FATAL_ERROR "the layout check failed without naming the planted include:\n${err}")
endif()
message(STATUS "the layout check refused the planted include")

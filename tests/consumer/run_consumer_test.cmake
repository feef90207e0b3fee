# Installs the built library into a scratch prefix, then configures, builds and runs a
# separate project that finds it with find_package(slds) and uses it on the shipped CMU
# clips (SLDS_SOURCE_DIR/data/cmu). Fails on any step.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${SLDS_BINARY_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
# The install has headers only under include/slds/, no fuzzing headers, and the
# generated version header.
foreach(expected include/slds/models/status.h include/slds/models/version.h
                 include/slds/gait/gait_pipeline.h include/slds/gait/gait_model.h)
  if(NOT EXISTS ${WORK_DIR}/prefix/${expected})
    message(FATAL_ERROR "the install lacks ${expected}")
  endif()
endforeach()
if(EXISTS ${WORK_DIR}/prefix/include/slds/mocap/fuzz)
  message(FATAL_ERROR "fuzzing headers were installed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/build
                -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer project failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer project failed: ${rc}")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer ${SLDS_SOURCE_DIR}/data/cmu ${WORK_DIR}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "consumer printed:\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer program failed: ${rc}")
endif()

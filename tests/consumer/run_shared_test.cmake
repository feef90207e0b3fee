# The shared library: its soname carries SOVERSION (libslds.so.0.3 for 0.3.x), the program
# linked against it needs that soname and loads it (ldd), and runs the README's example on
# the shipped clips. Fails on any step.

# Fails unless `readelf -d file` has an entry (SONAME, NEEDED) [libslds.so.SOVERSION].
function(expect_dynamic_entry file entry)
  execute_process(COMMAND readelf -d ${file} OUTPUT_VARIABLE dynamic RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "readelf -d ${file} failed: ${rc}")
  endif()
  if(NOT dynamic MATCHES "\\(${entry}\\)[^\n]*\\[libslds\\.so\\.${EXPECTED_SOVERSION}\\]")
    message(FATAL_ERROR "${file}: no ${entry} libslds.so.${EXPECTED_SOVERSION}:\n${dynamic}")
  endif()
endfunction()
expect_dynamic_entry(${LIBRARY} SONAME)
expect_dynamic_entry(${PROGRAM} NEEDED)
execute_process(COMMAND ldd ${PROGRAM} OUTPUT_VARIABLE loaded)
get_filename_component(library_dir ${LIBRARY} DIRECTORY)
if(NOT loaded MATCHES "libslds\\.so\\.${EXPECTED_SOVERSION} => ${library_dir}/")
  message(FATAL_ERROR "${PROGRAM} does not load ${library_dir}/libslds.so.${EXPECTED_SOVERSION}:\n${loaded}")
endif()
execute_process(COMMAND ${PROGRAM} ${DATA_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message(STATUS "quickstart printed:\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the quickstart failed: ${rc}")
endif()
if(NOT out MATCHES "35_03, 40 frames ahead: switching [0-9.]+ deg, zero velocity [0-9.]+ deg")
  message(FATAL_ERROR "the quickstart printed no error at 40 frames")
endif()

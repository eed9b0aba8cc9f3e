# Runs fastddsgen on ONE .idl file (invoked with cmake -P from idl/CMakeLists.txt).
#
# Inputs (-D): FASTDDSGEN, IDL_ROOT (include paths, ','-separated: the .idl tree, the .idl converted from
#              .msg/.srv, ...), IDL_FILE (absolute), NAME (file stem),
#              OUT_DIR (final <gen>/<pkg>/<msg|srv>), WORK_DIR (private scratch dir),
#              TYPEROS2 (ON/OFF).
#
# Why the scratch dir: fastddsgen also writes code for every included .idl into the
# output directory. Generating straight into <gen>/<pkg>/msg would make several rules
# write the same files (races, duplicate symbols when compiled). So each file is
# generated alone into WORK_DIR and only its own four files are copied to OUT_DIR.
#
# Hardening: the generated PubSubType::serialize/deserialize catch only
# NotEnoughMemoryException; a payload with a bad encapsulation header makes
# fastcdr throw BadParamException, which would escape into the DDS reader. The
# catch is widened to fastcdr's base Exception so any malformed payload makes
# deserialize() return false.
foreach(var FASTDDSGEN IDL_ROOT IDL_FILE NAME OUT_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "FastddsgenOne.cmake: ${var} not set")
  endif()
endforeach()

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/tmp ${OUT_DIR})
set(flags -replace -cs)
string(REPLACE "," ";" roots "${IDL_ROOT}")
foreach(r ${roots})
  list(APPEND flags -I ${r})
endforeach()
list(APPEND flags -t ${WORK_DIR}/tmp -d ${WORK_DIR})
if(TYPEROS2)
  list(PREPEND flags -typeros2)
endif()
execute_process(COMMAND ${FASTDDSGEN} ${flags} ${IDL_FILE}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
# fastddsgen 2.3.0 reports some errors on stdout with exit code 0: check the outputs too.
foreach(f ${NAME}.h ${NAME}.cxx ${NAME}PubSubTypes.h ${NAME}PubSubTypes.cxx)
  if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK_DIR}/${f} OR out MATCHES "ERROR")
    message(FATAL_ERROR "fastddsgen failed on ${IDL_FILE} (rc=${rc}):\n${out}\n${err}")
  endif()
endforeach()

file(READ ${WORK_DIR}/${NAME}PubSubTypes.cxx pubsub)
string(REPLACE "catch (eprosima::fastcdr::exception::NotEnoughMemoryException& /*exception*/)"
  "catch (eprosima::fastcdr::exception::Exception& /*exception: widened by ironflight*/)"
  patched "${pubsub}")
if(patched STREQUAL pubsub)
  message(FATAL_ERROR "FastddsgenOne.cmake: catch clause not found in ${NAME}PubSubTypes.cxx "
    "(fastddsgen version changed?)")
endif()
file(WRITE ${WORK_DIR}/${NAME}PubSubTypes.cxx "${patched}")

# A file whose content did not change keeps its content but gets a new time: the rule that ran is then
# satisfied (an output older than its inputs would make every build run fastddsgen again).
foreach(f ${NAME}.h ${NAME}.cxx ${NAME}PubSubTypes.h ${NAME}PubSubTypes.cxx)
  file(COPY_FILE ${WORK_DIR}/${f} ${OUT_DIR}/${f} ONLY_IF_DIFFERENT)
  file(TOUCH_NOCREATE ${OUT_DIR}/${f})
endforeach()

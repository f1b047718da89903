# Real clients, natively only (node and chromium are host programs): @foxglove/ws-protocol
# against the live view, the status page in headless Chromium, @mcap/core on the recordings.
# package.json + package-lock.json here; toolchain/install-deps runs `npm ci`. Each test plays
# a replay in real time, so they run one at a time.
if(NOT DOA_BUILD_TESTS OR CMAKE_CROSSCOMPILING)
  return()
endif()
find_program(DOA_NODE node)
if(NOT DOA_NODE)
  message(STATUS "node not found: the tests/node tests are not registered")
  return()
endif()
foreach(name foxglove_client status_page mcap_core)
  add_test(NAME node_${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-node-test ${PROJECT_BINARY_DIR} ${name}.test.mjs)
  set_tests_properties(node_${name} PROPERTIES LABELS node TIMEOUT 240 RUN_SERIAL TRUE
                                               SKIP_RETURN_CODE 77)
endforeach()

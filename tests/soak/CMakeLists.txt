# The daemon's soak, short: 1.5 min of the office drive through doa-slamd in real time with DOA
# on, status polled and the pose stream followed (tests/soak/soak.py; the
# 30-minute ASan and TSan runs are `make soak-long`). Native only: it runs the host's binaries.
if(DOA_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING AND TARGET doa-slamd AND TARGET doa-sim)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME daemon_soak_short_test
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/soak.py
                   --build ${PROJECT_BINARY_DIR} --minutes 1.5 --window-min 0.5
                   --work ${PROJECT_BINARY_DIR}/soak-short)
  # Real-time pacing: alone, like the other real-time replays.
  set_tests_properties(daemon_soak_short_test PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# Every tool binary with a bad flag (exit 2, the flag named) and --help (exit 0): their command
# lines all come from common/command_line.h. Registered once every folder has declared its
# targets (bench/ comes after tests/), for the tools this build has.
set_property(GLOBAL PROPERTY DOA_TOOL_FLAGS_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/check-tool-flags)

function(doa_add_tool_flag_tests)
  get_property(script GLOBAL PROPERTY DOA_TOOL_FLAGS_SCRIPT)
  # "TOOL,SUBCOMMAND,...": one entry per tool.
  set(tools
      "doa-slamd"
      "doa-slamctl,pose,status,save-map,watch"
      "doa-offline"
      "doa-sim,run,list,check,odometry"
      "doa-eval,ate,relations,detection"
      "doa-agent-eval"
      "doa-inspect,m10p,candump,make-sample"
      "doa-mcap,info,convert"
      "doa-train,train,export,parity,reward-check,probe"
      "doa-nn-golden"
      "doa-board-can-probe"
      "doa-board-serial-probe"
      "doa-board-can-player"
      "doa-board-liveview-probe"
      "doa-board-budgets"
      "doa-slam-update-probe"
      "doa-nn-instruction-probe"
      "doa-nn-parity-probe")
  foreach(entry IN LISTS tools)
    string(REPLACE "," ";" parts "${entry}")
    list(POP_FRONT parts tool)
    if(TARGET ${tool})
      add_test(NAME tool_flags_${tool} COMMAND ${script} $<TARGET_FILE:${tool}> ${parts})
      set_tests_properties(tool_flags_${tool} PROPERTIES TIMEOUT 60 LABELS tool_flags)
    endif()
  endforeach()
endfunction()

if(DOA_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL doa_add_tool_flag_tests)
endif()

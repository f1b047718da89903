# The live view: the WebSocket/HTTP transport (websocketpp, compiled as C++17: it does not
# build as C++20), the Foxglove protocol, the map as a grid, the server, the status page.
add_library(doa_liveview_transport STATIC ws_transport.cc)
add_library(doa::liveview_transport ALIAS doa_liveview_transport)
set_target_properties(doa_liveview_transport PROPERTIES CXX_STANDARD 17)
target_include_directories(doa_liveview_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(doa_liveview_transport PRIVATE doa::warnings doa_websocketpp
                                             PUBLIC Threads::Threads)
# GCC's -Wnull-dereference flags asio's own scheduler once inlined here, and -Wtsan its
# atomic_thread_fence in the tsan preset (warnings about inlined system code, which the
# system-header exemption does not cover).
set_source_files_properties(ws_transport.cc PROPERTIES COMPILE_OPTIONS
  "-Wno-null-dereference;$<$<CXX_COMPILER_ID:GNU>:-Wno-tsan>")

doa_library(NAME doa_liveview_protocol SOURCES foxglove_protocol.cc DEPS doa_nlohmann_json)

doa_library(NAME doa_liveview
  SOURCES grid_message.cc live_view.cc
  PUBLIC_DEPS doa::liveview_transport doa::liveview_protocol doa::daemon_base doa::mcap_robot
              doa::slam
  DEPS doa_nlohmann_json fmt::fmt)
doa_embed_files(TARGET doa_liveview OUTPUT www_files.cc FUNCTION doa::daemon::LiveViewWebFiles
  FILES www/index.html www/status.js www/status.css)

# armstack::foxglove_ws — a Foxglove WebSocket protocol v1 server on
# websocketpp + standalone asio (Debian's libwebsocketpp-dev, libasio-dev;
# what foxglove_bridge uses too). No DDS: services/foxglove feeds it.
# websocketpp 0.8 does not compile as C++20, so this library is C++17; its
# header is too, and keeps websocketpp out of its users' sight.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
armstack_add_library(NAME foxglove_ws SOURCES src/server.cpp
  DEPS Threads::Threads PRIVATE_DEPS nlohmann_json::nlohmann_json)
set_target_properties(armstack_foxglove_ws PROPERTIES CXX_STANDARD 17)
target_include_directories(armstack_foxglove_ws SYSTEM PRIVATE
  ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_compile_definitions(armstack_foxglove_ws PRIVATE ASIO_STANDALONE)

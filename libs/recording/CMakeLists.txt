# armstack::recording — generic DDS recorder: every discovered topic (by
# DCPSPublication) taken raw with dds_takecdr and written to MCAP.
armstack_add_library(NAME recording
  SOURCES src/loss.cpp src/endpoint.cpp src/recorder.cpp
  DEPS armstack::dds armstack::log armstack::dyntype Threads::Threads)

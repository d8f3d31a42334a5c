# armstack::replay — republishes recorded MCAP samples byte for byte through a
# raw-bytes sertype (Cyclone 0.10.2 exports no way to reuse a writer's own).
armstack_add_library(NAME replay
  SOURCES src/raw_writer.cpp src/replayer.cpp
  DEPS armstack::log armstack::dyntype armstack::dds armstack::runtime CycloneDDS::ddsc)

armstack_add_library(NAME dds
  SOURCES src/error.cpp src/domain.cpp src/qos.cpp src/entity.cpp src/topic.cpp src/listener.cpp
  DEPS armstack::topics CycloneDDS::ddsc)

armstack_add_library(NAME dds
  SOURCES src/error.cpp src/domain.cpp src/qos.cpp src/entity.cpp src/topic.cpp src/listener.cpp
  DEPS armstack::topics armstack::security CycloneDDS::ddsc)
# The DDS-Security plugins (auth, access control, crypto) of Debian's
# libddsc0debian live beside libddsc, in a directory of their own.
get_target_property(ddsc_location CycloneDDS::ddsc LOCATION)
get_filename_component(ddsc_dir "${ddsc_location}" DIRECTORY)
find_path(ARMSTACK_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
  HINTS "${ddsc_dir}/libddsc0debian" "${ddsc_dir}" NO_DEFAULT_PATH)
if(NOT ARMSTACK_DDS_SECURITY_PLUGIN_DIR)
  message(FATAL_ERROR "Cyclone DDS security plugins not found beside ${ddsc_location}")
endif()
target_compile_definitions(armstack_dds PRIVATE
  ARMSTACK_DDS_SECURITY_PLUGIN_DIR="${ARMSTACK_DDS_SECURITY_PLUGIN_DIR}")

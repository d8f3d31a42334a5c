# Other DDS stacks: the project's IDL through eProsima's fastddsgen.
armstack_add_gtest(NAME test_interop SOURCES test_portable_idl.cpp
  DEPS armstack::test_support LABELS integration TIMEOUT 180)

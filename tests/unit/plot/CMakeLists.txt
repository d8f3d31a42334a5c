armstack_add_gtest(NAME test_plot
  SOURCES
    test_ticks.cpp
    test_downsample.cpp
    test_xml.cpp
    test_chart.cpp
  DEPS armstack::plot)

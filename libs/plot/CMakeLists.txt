# armstack::plot — pure SVG chart writer (standard library only): nice axis
# ticks, min/max downsampling, XML escaping and checking, multi-panel
# time-series figures.
armstack_add_library(NAME plot
  SOURCES
    src/ticks.cpp
    src/downsample.cpp
    src/xml.cpp
    src/chart.cpp)

# armstack::log — MCAP writer, reader and recoverer (MCAP specification,
# foxglove/mcap docs/specification). Pure: no DDS, no spdlog; only libzstd
# for chunk compression. CRC32 is implemented here, so no zlib.
find_package(PkgConfig REQUIRED)
if(NOT TARGET PkgConfig::ZSTD)
  # GLOBAL: the static library's link interface names this target, and it is
  # linked from other directories (tests, tools).
  pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
endif()

armstack_add_library(NAME log
  SOURCES
    src/chunk.cpp
    src/codec.cpp
    src/crc32.cpp
    src/file_writer.cpp
    src/io.cpp
    src/mcap_reader.cpp
    src/mcap_writer.cpp
    src/recover.cpp
  PRIVATE_DEPS PkgConfig::ZSTD)
# Header.library defaults to "armstack <version>".
target_compile_definitions(armstack_log PRIVATE ARMSTACK_LOG_VERSION="${PROJECT_VERSION}")

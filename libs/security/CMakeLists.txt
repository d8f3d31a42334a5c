find_package(OpenSSL 3 REQUIRED)
# Keys, certificates, S/MIME-signed documents: no DDS here, so the keystore
# can be made and checked on a machine without a running stack.
armstack_add_library(NAME security
  SOURCES src/pki.cpp src/documents.cpp src/keystore.cpp
  DEPS OpenSSL::Crypto)

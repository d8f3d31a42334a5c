armstack_add_gtest(NAME test_runtime SOURCES test_runtime.cpp test_pi_mutex.cpp test_domain_claim.cpp test_latency_histogram.cpp test_stall_injector.cpp test_stamp_age.cpp DEPS armstack::runtime)

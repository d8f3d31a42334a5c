// The one source of armstack_test_pch: the target exists to build the
// tests' precompiled header (cmake/ArmstackHelpers.cmake).

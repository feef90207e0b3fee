// The source of slds_test_pch (tests/CMakeLists.txt): a target that only builds the
// precompiled header the test programs reuse. It defines nothing.

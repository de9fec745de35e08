// The host of the tests' precompiled header (tests/test_pch.hpp, tests/CMakeLists.txt):
// this program only compiles the PCH that the test programs reuse; it holds no test.

// The tests' precompiled header (tests/CMakeLists.txt: dcservo_test_pch, reused by every
// test but core_preconditions_test): what most tests include, directly or through the
// headers they test, parsed once per build instead of once per test. It is included
// ahead of each test's own includes; a test still includes what it uses (with
// -DDCSERVO_TEST_PCH=OFF it compiles without this header).
#pragma once

// GoogleTest: every test.
#include <gtest/gtest.h>

// The standard library headers the tests and the core include most.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

// nlohmann/json: the edge headers' summaries and field lists (a third of the tests).
#if __has_include(<nlohmann/json.hpp>)
#include <nlohmann/json.hpp>
#endif

// The scenario, and through it the closed loop and the core's models, controllers and
// sensors (most of the tests include some of them).
#include "dcservo/scenario/scenario.hpp"

// libFuzzer harness: every controller's step gives a finite voltage within the limit.
#include "fuzz_targets.hpp"
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dcservo::fuzz::fuzz_controller(data, size);
  return 0;
}

// libFuzzer harness: the scenario loader must only ever throw ConfigError.
#include "fuzz_targets.hpp"
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dcservo::fuzz::fuzz_loader(data, size);
  return 0;
}

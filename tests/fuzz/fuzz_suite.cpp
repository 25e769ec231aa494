// Suite files (JSON with comments), parsed and validated without loading their worlds.
#include "fuzz_support.hpp"
#include "sarbench/eval/suite.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = sarbench::fuzz::write_input(data, size, "suite.json");
  return sarbench::fuzz::run([&] {
    const sarbench::eval::Suite s = sarbench::eval::load_suite_file(path);
    (void)sarbench::eval::suite_json(s);
  });
}

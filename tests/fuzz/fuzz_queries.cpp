// Query files: MovingAI .3dscen (against a 64^3 map) and CSV start/goal lists.
#include "fuzz_support.hpp"
#include "sarbench/eval/queries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = sarbench::fuzz::write_input(data, size, std::string("queries") + FUZZ_EXT);
  return sarbench::fuzz::run([&] {
    sarbench::maps::GridGeometry g;
    g.resolution = 1.0;
    g.size = sarbench::maps::Index3(64, 64, 64);
    sarbench::eval::load_queries(path, g, 0);
  });
}

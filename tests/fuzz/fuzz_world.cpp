// World files: FUZZ_EXT (.bt, .ot, .pcd, .ply, .3dmap) read by load_world with a 256 MiB grid budget.
#include "fuzz_support.hpp"
#include "sarbench/maps_io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = sarbench::fuzz::write_input(data, size, std::string("world") + FUZZ_EXT);
  return sarbench::fuzz::run([&] {
    sarbench::maps::LoadOptions o;
    o.memory_budget_bytes = std::size_t{256} << 20;
    sarbench::maps::load_world(path, o);
  });
}

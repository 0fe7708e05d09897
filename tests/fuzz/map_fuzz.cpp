// libFuzzer harness for the map readers (planner/maps.h): the first byte picks the format
// (box list as YAML or JSON, OctoMap .bt, Wingman raw), the rest is the file, written to a
// per-process file in /dev/shm with that format's extension. A hostile map file may only end in a
// MapError naming the file; any other exception, a crash, a hang, an allocation beyond the
// fuzzer's RSS limit or a sanitizer report is a bug. Inputs that ever failed live in
// tests/fuzz/regressions/map/ and replay as a test.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "planner/maps.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* kExtensions[] = {".yaml", ".json", ".bt", ".raw"};
  const int format = data[0] % 4;
  const std::string path =
      "/dev/shm/wingman-map-fuzz-" + std::to_string(::getpid()) + kExtensions[format];
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    switch (format) {
      case 0:
      case 1:
        (void)wingman::planner::LoadBoxesFile(path);
        break;
      case 2:
        (void)wingman::planner::LoadOctomapFile(path);
        break;
      default:
        (void)wingman::planner::LoadRawFile(path);
    }
  } catch (const wingman::planner::MapError& e) {
    if (std::string(e.what()).find(path) == std::string::npos) std::abort();  // must name the file
  }
  std::remove(path.c_str());  // (left behind, 4 files per fuzzer process stayed in /dev/shm)
  return 0;
}

// libFuzzer harness for the config reader: ResolveConfig<AppConfig> (common/config.h) on a YAML
// file whose bytes the fuzzer chooses (given to the reader as a memfd path, so nothing touches the
// disk). A hostile config file may only end in a ConfigError (what, where, which value: the
// message names the file or the key); any other exception, a crash, a hang or a sanitizer report
// is a bug. Inputs that ever failed live in tests/fuzz/regressions/config/ and replay as a test.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/app_config.h"
#include "common/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const int fd = memfd_create("wingman-config-fuzz.yaml", 0);
  if (fd < 0) std::abort();
  if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) {
    std::abort();
  }
  static const std::string path = "/proc/self/fd/" + std::to_string(fd);
  try {
    wingman::AppConfig config = wingman::ResolveConfig<wingman::AppConfig>(path, {});
    (void)config;
  } catch (const wingman::ConfigError& e) {
    // The expected outcome for bad input: a message that says where.
    const std::string what = e.what();
    if (what.empty()) std::abort();
  }
  return 0;
}

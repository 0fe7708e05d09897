// The whole Wingman configuration tree: one section per module. Every sub-command resolves the
// same tree, so `wingman <cmd> --print-config` shows every key with its documentation.
// Modules own their Options structs (with Visit); this file only assembles them.
#pragma once

#include <cstdint>
#include <string>

#include "common/config.h"

namespace wingman {

struct RunOptions {
  std::string dir = "runs";  // parent folder of run folders
  std::string name;          // run folder name; empty = <command>-<date>-<time>
  std::string log_level = "info";
  template <class V>
  void Visit(V& v) {
    v.Field("dir", dir, "parent folder of the run folders");
    v.Field("name", name, "run folder name (empty: <command>-<date>-<time>)");
    v.Choice("log_level", log_level, "log level", {"trace", "debug", "info", "warn", "error"});
  }
};

struct AppConfig {
  uint64_t seed = 1;  // master seed; every component derives its own seed from it
  RunOptions run;

  template <class V>
  void Visit(V& v) {
    v.Field("seed", seed, "master seed: every RNG derives from it (seed + component id)");
    v.Section("run", run);
  }
};

}  // namespace wingman

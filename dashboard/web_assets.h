// The page's files (dashboard/web/), compiled into the library by embed_web.cmake so that the
// binary serves the dashboard wherever it runs.
#pragma once

#include <cstddef>
#include <string_view>

namespace wingman::dashboard {

struct EmbeddedFile {
  const char* name;
  const char* data;
  size_t size;
};

// nullptr if no such file was embedded.
const EmbeddedFile* FindEmbeddedWebFile(std::string_view name);

}  // namespace wingman::dashboard

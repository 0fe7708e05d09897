// Server-sent events (HTML Living Standard, "Server-sent events", section 9.2): the framing the
// server writes and a parser for it (the page uses the browser's EventSource; tests use this).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace wingman::dashboard {

// One event: "event: <type>\n", "id: <id>\n", one "data: " line per line of `data`, "\n".
// Throws std::invalid_argument if `type` contains a line break (it would end the field).
std::string SseEvent(std::string_view type, std::string_view data,
                     std::optional<uint64_t> id = std::nullopt);
// A comment line (": text\n\n"): keeps the connection alive, ignored by EventSource.
std::string SseComment(std::string_view text);
// "retry: <ms>\n\n": how long EventSource waits before reconnecting.
std::string SseRetry(int milliseconds);

struct SseMessage {
  std::string type = "message";
  std::string data;
  std::string id;
};

// Incremental parser: feed bytes as they arrive, collect complete events. Handles CRLF, CR and
// LF line ends, multi-line data, comments and fields without a space after the colon.
class SseParser {
 public:
  std::vector<SseMessage> Feed(std::string_view bytes);

 private:
  void Line(std::string_view line, std::vector<SseMessage>* out);
  std::string buffer_;
  bool last_was_cr_ = false;
  SseMessage current_;
  bool has_data_ = false;
  std::string last_id_;
};

}  // namespace wingman::dashboard

#include "dashboard/sse.h"

#include <stdexcept>

namespace wingman::dashboard {

std::string SseEvent(std::string_view type, std::string_view data, std::optional<uint64_t> id) {
  if (type.find_first_of("\r\n") != std::string_view::npos) {
    throw std::invalid_argument("SSE event type must be one line, got '" + std::string(type) + "'");
  }
  std::string out;
  out.reserve(data.size() + type.size() + 32);
  if (!type.empty()) out.append("event: ").append(type).append("\n");
  if (id) out.append("id: ").append(std::to_string(*id)).append("\n");
  // Every line of the payload becomes one data field; the client joins them with '\n'.
  size_t start = 0;
  while (true) {
    const size_t end = data.find_first_of("\r\n", start);
    out.append("data: ").append(data.substr(start, end - start)).append("\n");
    if (end == std::string_view::npos) break;
    start = end + 1;
    if (data[end] == '\r' && start < data.size() && data[start] == '\n') ++start;
  }
  out.append("\n");
  return out;
}

std::string SseComment(std::string_view text) {
  std::string out = ": ";
  for (char c : text) out.push_back(c == '\n' || c == '\r' ? ' ' : c);
  return out + "\n\n";
}

std::string SseRetry(int milliseconds) { return "retry: " + std::to_string(milliseconds) + "\n\n"; }

std::vector<SseMessage> SseParser::Feed(std::string_view bytes) {
  std::vector<SseMessage> out;
  for (char c : bytes) {
    if (c == '\n' && last_was_cr_) {  // the LF of a CRLF pair
      last_was_cr_ = false;
      continue;
    }
    last_was_cr_ = c == '\r';
    if (c == '\r' || c == '\n') {
      Line(buffer_, &out);
      buffer_.clear();
    } else {
      buffer_.push_back(c);
    }
  }
  return out;
}

void SseParser::Line(std::string_view line, std::vector<SseMessage>* out) {
  if (line.empty()) {  // dispatch
    if (has_data_) {
      if (!current_.data.empty() && current_.data.back() == '\n') current_.data.pop_back();
      current_.id = last_id_;
      out->push_back(std::move(current_));
    }
    current_ = SseMessage{};
    has_data_ = false;
    return;
  }
  if (line.front() == ':') return;  // comment
  const size_t colon = line.find(':');
  std::string_view field = line.substr(0, colon);
  std::string_view value = colon == std::string_view::npos ? "" : line.substr(colon + 1);
  if (!value.empty() && value.front() == ' ') value.remove_prefix(1);
  if (field == "event") {
    current_.type = std::string(value);
  } else if (field == "data") {
    current_.data.append(value).push_back('\n');
    has_data_ = true;
  } else if (field == "id") {
    last_id_ = std::string(value);
  }
}

}  // namespace wingman::dashboard

#include "common/tensorboard.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "common/metrics_record.h"

namespace wingman {
namespace {

namespace fs = std::filesystem;

// Byte-at-a-time table of the reflected polynomial 0x82F63B78.
std::array<uint32_t, 256> MakeCrc32cTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    table[i] = c;
  }
  return table;
}

void PutFixed32(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void PutFixed64(std::string* out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void PutVarint(std::string* out, uint64_t v) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

// Protobuf wire format: key = field_number << 3 | wire type (0 varint, 1 fixed64,
// 2 length-delimited, 5 fixed32).
void PutKey(std::string* out, int field, int wire_type) {
  PutVarint(out, static_cast<uint64_t>(field) << 3 | static_cast<uint64_t>(wire_type));
}

void PutBytes(std::string* out, int field, std::string_view bytes) {
  PutKey(out, field, 2);
  PutVarint(out, bytes.size());
  out->append(bytes);
}

// Event fields 1 (wall_time) and 2 (step). As proto3 serializers do, a field at its default
// (0) is left out, so that a protobuf library re-serializes an event to the same bytes.
std::string EventHeader(double wall_time, int64_t step) {
  std::string e;
  uint64_t bits;
  static_assert(sizeof(bits) == sizeof(wall_time));
  std::memcpy(&bits, &wall_time, sizeof(bits));
  if (bits != 0) {
    PutKey(&e, 1, 1);
    PutFixed64(&e, bits);
  }
  if (step != 0) {
    PutKey(&e, 2, 0);
    PutVarint(&e, static_cast<uint64_t>(step));  // int64: two's complement, as protobuf does
  }
  return e;
}

double UnixTime() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// events.out.tfevents.<unix time, 10 digits>.<hostname>, as TensorFlow's EventsWriter names it;
// ".1", ".2", ... when two writers start in the same second (TensorBoard reads every file whose
// name contains "tfevents").
std::FILE* CreateEventFile(const fs::path& dir, fs::path* file) {
  char host[256] = "localhost";
  if (::gethostname(host, sizeof(host) - 1) != 0) std::strcpy(host, "localhost");
  host[sizeof(host) - 1] = '\0';
  char stamp[32];
  std::snprintf(stamp, sizeof(stamp), "%010lld",
                static_cast<long long>(std::chrono::duration_cast<std::chrono::seconds>(
                                           std::chrono::system_clock::now().time_since_epoch())
                                           .count()));
  const std::string base = std::string("events.out.tfevents.") + stamp + "." + host;
  for (int n = 0; n < 100; ++n) {
    *file = dir / (n == 0 ? base : base + "." + std::to_string(n));
    std::FILE* f = std::fopen(file->c_str(), "wbx");  // x: fail if it exists
    if (f) return f;
    if (errno != EEXIST) {
      throw std::system_error(errno, std::generic_category(), "create " + file->string());
    }
  }
  throw std::runtime_error("no free event file name in '" + dir.string() + "' for " + base);
}

}  // namespace

uint32_t Crc32c(std::string_view data) {
  static const std::array<uint32_t, 256> table = MakeCrc32cTable();
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : data) c = table[(c ^ b) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

uint32_t MaskCrc32c(uint32_t crc) { return ((crc >> 15) | (crc << 17)) + 0xa282ead8u; }

std::string FrameRecord(std::string_view data) {
  std::string out;
  out.reserve(data.size() + 16);
  PutFixed64(&out, data.size());
  PutFixed32(&out, MaskCrc32c(Crc32c(std::string_view(out.data(), 8))));
  out.append(data);
  PutFixed32(&out, MaskCrc32c(Crc32c(data)));
  return out;
}

std::string EncodeFileVersionEvent(double wall_time, std::string_view version) {
  std::string e = EventHeader(wall_time, 0);
  PutBytes(&e, 3, version);
  return e;
}

std::string EncodeScalarsEvent(double wall_time, int64_t step,
                               const std::vector<std::pair<std::string, float>>& scalars) {
  std::string summary;
  for (const auto& [tag, value] : scalars) {
    std::string v;
    PutBytes(&v, 1, tag);  // Value.tag
    PutKey(&v, 2, 5);      // Value.simple_value, a float
    uint32_t bits;
    static_assert(sizeof(bits) == sizeof(value));
    std::memcpy(&bits, &value, sizeof(bits));
    PutFixed32(&v, bits);
    PutBytes(&summary, 1, v);  // Summary.value
  }
  std::string e = EventHeader(wall_time, step);
  PutBytes(&e, 5, summary);  // Event.summary
  return e;
}

TensorBoardWriter::TensorBoardWriter(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("TensorBoard folder '" + dir.string() + "': " + ec.message());
  out_ = CreateEventFile(dir, &file_);
  Append(EncodeFileVersionEvent(UnixTime(), "brain.Event:2"));
}

TensorBoardWriter::~TensorBoardWriter() {
  if (out_) std::fclose(out_);
}

void TensorBoardWriter::Write(const nlohmann::json& record) {
  if (const auto step = RecordEnvSteps(record)) last_step_ = *step;
  const std::string kind = RecordKind(record);
  std::vector<std::pair<std::string, float>> scalars;
  for (const RecordScalar& s : RecordScalars(record)) {
    scalars.emplace_back(kind + "/" + s.name, s.value.get<float>());
  }
  if (!scalars.empty()) Append(EncodeScalarsEvent(UnixTime(), last_step_, scalars));
}

void TensorBoardWriter::Append(const std::string& event) {
  const std::string record = FrameRecord(event);
  if (std::fwrite(record.data(), 1, record.size(), out_) == record.size() &&
      std::fflush(out_) == 0) {
    return;
  }
  if (failed_writes_++ == 0) {
    spdlog::warn("TensorBoard event file {}: write failed ({}); later failures are only counted",
                 file_.string(), std::strerror(errno));
  }
}

}  // namespace wingman

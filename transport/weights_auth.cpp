#include "transport/weights_auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace wingman::transport {

namespace {

void PutU64(HMAC_CTX* ctx, uint64_t v) {
  uint8_t b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
  HMAC_Update(ctx, b, sizeof b);
}

void PutString(HMAC_CTX* ctx, const std::string& s) {
  PutU64(ctx, s.size());
  HMAC_Update(ctx, reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

RunKey NewRunKey() {
  RunKey key;
  if (RAND_bytes(key.data(), static_cast<int>(key.size())) != 1) {
    throw std::runtime_error("NewRunKey: OpenSSL RAND_bytes failed");
  }
  return key;
}

std::string RunKeyHex(const RunKey& key) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  for (uint8_t b : key) {
    hex.push_back(kDigits[b >> 4]);
    hex.push_back(kDigits[b & 15]);
  }
  return hex;
}

std::optional<RunKey> RunKeyFromEnvironment() {
  const char* text = std::getenv(kRunKeyVariable);
  if (!text || !*text) return std::nullopt;
  const std::string hex(text);
  RunKey key;
  if (hex.size() != 2 * key.size()) {
    throw std::invalid_argument(std::string("$") + kRunKeyVariable + " must be " +
                                std::to_string(2 * key.size()) + " hex digits, got " +
                                std::to_string(hex.size()) + " characters");
  }
  for (size_t i = 0; i < key.size(); ++i) {
    const int hi = HexDigit(hex[2 * i]), lo = HexDigit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      throw std::invalid_argument(std::string("$") + kRunKeyVariable +
                                  ": not a hex digit at position " + std::to_string(2 * i));
    }
    key[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return key;
}

WeightsMac SignWeights(const RunKey& key, const WeightsMessage& w) {
  HMAC_CTX* ctx = HMAC_CTX_new();
  if (!ctx ||
      HMAC_Init_ex(ctx, key.data(), static_cast<int>(key.size()), EVP_sha256(), nullptr) != 1) {
    HMAC_CTX_free(ctx);
    throw std::runtime_error("SignWeights: OpenSSL HMAC_Init_ex failed");
  }
  PutString(ctx, w.run_id);
  PutU64(ctx, w.version);
  PutString(ctx, w.architecture);
  PutU64(ctx, w.params.size());
  // The floats' bytes as they are in memory (little-endian on every host Wingman runs on).
  HMAC_Update(ctx, reinterpret_cast<const uint8_t*>(w.params.data()),
              w.params.size() * sizeof(float));
  WeightsMac mac{};
  unsigned int len = 0;
  HMAC_Final(ctx, mac.data(), &len);
  HMAC_CTX_free(ctx);
  return mac;
}

const char* ToString(WeightsVerdict verdict) {
  switch (verdict) {
    case WeightsVerdict::kAccepted:
      return "accepted";
    case WeightsVerdict::kNonFinite:
      return "non_finite";
    case WeightsVerdict::kUnsigned:
      return "unsigned";
    case WeightsVerdict::kBadSignature:
      return "bad_signature";
  }
  return "unknown";
}

WeightsVerdict CheckWeights(const std::optional<RunKey>& key, const WeightsMessage& w) {
  if (key) {
    if (w.mac.size() != std::tuple_size_v<WeightsMac>) return WeightsVerdict::kUnsigned;
    const WeightsMac expected = SignWeights(*key, w);
    if (CRYPTO_memcmp(expected.data(), w.mac.data(), expected.size()) != 0) {
      return WeightsVerdict::kBadSignature;
    }
  }
  for (float x : w.params) {
    if (!std::isfinite(x)) return WeightsVerdict::kNonFinite;
  }
  return WeightsVerdict::kAccepted;
}

}  // namespace wingman::transport

// DDS-Security for a Wingman participant: turns a role and a credentials folder (made by
// deploy/security/make-credentials) into the DomainParticipantQos properties of the three builtin
// plugins of Fast DDS 2.9 (OMG DDS-Security 1.1, section 9):
//   authentication  builtin.PKI-DH              X.509 identity, ECDSA + ECDH key agreement
//   access control  builtin.Access-Permissions  signed governance and permissions documents
//   cryptography    builtin.AES-GCM-GMAC        AES-GCM encryption / GMAC signatures
// Fast DDS only reads `file://` URIs here; a plain path silently fails authentication, so every
// path below is made absolute and prefixed. Header-only so that any *_dds.* file can use it.
#pragma once

#include <array>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace wingman::transport {

// The roles that make-credentials issues identities for.
inline constexpr std::array<std::string_view, 3> kSecurityRoles = {"learner", "worker",
                                                                   "dashboard"};

// The (name, value) properties that enable DDS-Security for `role` with the credentials in `dir`.
// Throws std::invalid_argument naming the role or the missing file.
inline std::vector<std::pair<std::string, std::string>> SecurityProperties(
    const std::filesystem::path& dir, std::string_view role) {
  bool known = false;
  for (auto r : kSecurityRoles) known = known || r == role;
  if (!known) {
    throw std::invalid_argument("security role '" + std::string(role) +
                                "' is not one of learner, worker, dashboard");
  }
  const std::filesystem::path root = std::filesystem::absolute(dir).lexically_normal();
  auto uri = [&](const std::filesystem::path& relative) {
    const std::filesystem::path file = root / relative;
    if (!std::filesystem::is_regular_file(file)) {
      throw std::invalid_argument("security credentials: missing file '" + file.string() +
                                  "' (make it with deploy/security/make-credentials --out " +
                                  root.string() + ")");
    }
    return "file://" + file.string();
  };
  const std::string ca = uri("ca.pem");
  const std::string r(role);
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", ca},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(r + "/cert.pem")},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(r + "/key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", ca},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri("governance.p7s")},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri("permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

// Adds the security properties to `qos` (replacing earlier dds.sec.* values, so a profile from XML
// and this call never disagree). Participant creation then fails if the files are not valid.
inline void EnableSecurity(eprosima::fastdds::dds::DomainParticipantQos& qos,
                           const std::filesystem::path& dir, std::string_view role) {
  auto wanted = SecurityProperties(dir, role);
  auto& props = qos.properties().properties();
  std::vector<eprosima::fastrtps::rtps::Property> kept;
  for (auto& p : props) {
    if (p.name().rfind("dds.sec.", 0) != 0) kept.push_back(p);
  }
  props = std::move(kept);
  for (auto& [name, value] : wanted) props.emplace_back(name, value);
}

}  // namespace wingman::transport

// `wingman launch --secure`: the run's DDS-Security credentials and one Fast DDS profile file per
// role. Credentials come from --credentials DIR (made by deploy/security/make-credentials) or, by
// default, are made once into RUN/credentials; the profiles are deploy/multihost/site-profiles'
// copies of the QoS file with the nine security properties (file:// URIs) of that role, written to
// RUN/security/ROLE.xml, and each child process reads its own through transport.qos_file.
#pragma once

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "common/config.h"
#include "common/run_dir.h"

#ifndef WINGMAN_DEPLOY_DIR
#error "WINGMAN_DEPLOY_DIR must name the source tree's deploy/ folder"
#endif

namespace wingman::app {

// deploy/ of the source tree; $WINGMAN_DEPLOY_DIR overrides it (an installed copy).
inline std::filesystem::path DeployDir() {
  if (const char* env = std::getenv("WINGMAN_DEPLOY_DIR"); env && *env) return env;
  return WINGMAN_DEPLOY_DIR;
}

inline std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// role -> profile file. Throws ConfigError when the credentials are incomplete or a tool fails.
inline std::map<std::string, std::string> PrepareSecureProfiles(const RunDir& dir,
                                                                std::string credentials,
                                                                const std::string& qos_file) {
  namespace fs = std::filesystem;
  const fs::path deploy = DeployDir();
  const fs::path log = dir.logs_dir() / "security.log";
  if (credentials.empty()) {
    credentials = (dir.root() / "credentials").string();
    if (!fs::exists(fs::path(credentials) / "ca.pem")) {
      const std::string cmd = ShellQuote((deploy / "security/make-credentials").string()) +
                              " --out " + ShellQuote(credentials) + " >>" +
                              ShellQuote(log.string()) + " 2>&1";
      if (std::system(cmd.c_str()) != 0) {
        throw ConfigError("--secure: deploy/security/make-credentials failed (see " + log.string() +
                          ")");
      }
      spdlog::info("--secure: made the run's credentials in {}", credentials);
    }
  }
  credentials = fs::absolute(credentials).string();
  const fs::path out_dir = dir.root() / "security";
  fs::create_directories(out_dir);
  std::map<std::string, std::string> profiles;
  for (const char* role : {"learner", "worker", "dashboard"}) {
    const fs::path out = fs::absolute(out_dir / (std::string(role) + ".xml"));
    std::string cmd = ShellQuote((deploy / "multihost/site-profiles").string()) +
                      " --credentials " + ShellQuote(credentials) + " --role " + role + " --out " +
                      ShellQuote(out.string());
    if (!qos_file.empty()) cmd += " --base " + ShellQuote(qos_file);
    cmd += " >>" + ShellQuote(log.string()) + " 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      throw ConfigError("--secure: no " + std::string(role) + " profile from --credentials " +
                        credentials + " (deploy/multihost/site-profiles failed; see " +
                        log.string() + ")");
    }
    profiles[role] = out.string();
  }
  return profiles;
}

}  // namespace wingman::app

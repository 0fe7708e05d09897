#include "launch/secure_profiles.h"

#include <spdlog/spdlog.h>

#include <cstdlib>

#include "common/config.h"

#ifndef WINGMAN_DEPLOY_DIR
#error "WINGMAN_DEPLOY_DIR must name the source tree's deploy/ folder"
#endif

namespace wingman::launch {

namespace fs = std::filesystem;

fs::path DeployDir() {
  if (const char* env = std::getenv("WINGMAN_DEPLOY_DIR"); env && *env) return env;
  return WINGMAN_DEPLOY_DIR;
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

// Made once per run folder: a second launch of the run (--resume) finds them there.
std::string MakeRunCredentials(const RunDir& dir, const fs::path& deploy, const fs::path& log) {
  const std::string credentials = (dir.root() / "credentials").string();
  if (fs::exists(fs::path(credentials) / "ca.pem")) return credentials;
  const std::string cmd = ShellQuote((deploy / "security/make-credentials").string()) + " --out " +
                          ShellQuote(credentials) + " >>" + ShellQuote(log.string()) + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    throw ConfigError("--secure: deploy/security/make-credentials failed (see " + log.string() +
                      ")");
  }
  spdlog::info("--secure: made the run's credentials in {}", credentials);
  return credentials;
}

}  // namespace

std::map<std::string, std::string> PrepareSecureProfiles(const RunDir& dir, std::string credentials,
                                                         const std::string& qos_file) {
  const fs::path deploy = DeployDir();
  const fs::path log = dir.logs_dir() / "security.log";
  if (credentials.empty()) credentials = MakeRunCredentials(dir, deploy, log);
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

}  // namespace wingman::launch

// `wingman launch --secure`: the run's DDS-Security credentials and one Fast DDS profile file per
// role. Credentials come from --credentials DIR (made by deploy/security/make-credentials) or, by
// default, are made once into RUN/credentials; the profiles are deploy/multihost/site-profiles'
// copies of the QoS file with the nine security properties (file:// URIs) of that role, written to
// RUN/security/ROLE.xml, and each child process reads its own through transport.qos_file.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "common/run_dir.h"

namespace wingman::launch {

// deploy/ of the source tree; $WINGMAN_DEPLOY_DIR overrides it (an installed copy).
std::filesystem::path DeployDir();

// `s` as one word for /bin/sh, in single quotes.
std::string ShellQuote(const std::string& s);

// role ("learner", "worker", "dashboard") -> profile file. `credentials` empty: made in
// RUN/credentials unless there already. Throws ConfigError when the credentials are incomplete or
// a tool fails (its output is in RUN/logs/security.log).
std::map<std::string, std::string> PrepareSecureProfiles(const RunDir& dir, std::string credentials,
                                                         const std::string& qos_file);

}  // namespace wingman::launch

// A planned scenario set in one binary file: the maps, their clearance fields and every scenario
// (paths, masters, conflict), exactly as planned (doubles bit for bit), so that a set read back
// flies the same episodes as the set that was written.
//
// `wingman worker` plans its training scenarios (FM², Ceres) and hands them to the worker program
// (build/wingman-worker, which has no planner) through such a file; the format is in
// docs/scenario-file.md. Reading checks everything it reads: a truncated or altered file is
// refused with a ScenarioFileError naming the file, the byte offset and the value.
#pragma once

#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "planner/scenario.h"

namespace wingman::worker {

class ScenarioFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Maps and clearance fields shared between scenarios (the same shared_ptr) are written once and
// shared again when read. Throws ScenarioFileError when a scenario has no map or clearance field.
void WriteScenarios(const std::vector<planner::Scenario>& scenarios, std::ostream& out);
void WriteScenarioFile(const std::vector<planner::Scenario>& scenarios, const std::string& path);

// `where` names the source in error messages (a file path).
std::vector<planner::Scenario> ReadScenarios(std::istream& in, const std::string& where);
std::vector<planner::Scenario> ReadScenarioFile(const std::string& path);

// The scenarios in a new memory file (memfd_create, without close-on-exec, so that a program this
// process execs reads it as /proc/self/fd/N); returns its descriptor. Throws ScenarioFileError.
int WriteScenarioMemoryFile(const std::vector<planner::Scenario>& scenarios);
// The scenarios of the file open as descriptor `fd` (/proc/self/fd/N), closed once read.
std::vector<planner::Scenario> TakeScenarioFile(int fd);

}  // namespace wingman::worker

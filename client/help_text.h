#pragma once

// What mspddp-client prints for --help (the global usage), COMMAND --help (that command's own
// flags with units and defaults) and --version.

#include <string>

#include "absl/status/statusor.h"

namespace mspddp::client {

std::string UsageText();

// plan, demo, info or health; an error for any other name.
absl::StatusOr<std::string> CommandHelp(const std::string& command);

// "mspddp-client 0.1.0": the project's version (CMake's PROJECT_VERSION).
std::string VersionText();

}  // namespace mspddp::client

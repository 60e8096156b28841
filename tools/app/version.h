// The build's identity, recorded in every output's metadata.
#pragma once

namespace tof::app {

// The git commit the build was configured from (CMake's TOF_GIT_COMMIT, "unknown" outside git).
const char* version_string();

}  // namespace tof::app

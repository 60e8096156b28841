#include "tools/app/version.h"

// tools/CMakeLists.txt defines TOF_GIT_COMMIT for tof_app (CMakeLists.txt falls back to "unknown").
const char* tof::app::version_string() { return TOF_GIT_COMMIT; }

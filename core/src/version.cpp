#include "riskplan/core/version.h"

namespace riskplan {
const char* versionString() { return RISKPLAN_VERSION_STRING; }
}  // namespace riskplan

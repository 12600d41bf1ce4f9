#pragma once

namespace riskplan {
// Library version "MAJOR.MINOR.PATCH", from the CMake project version.
const char* versionString();
}  // namespace riskplan

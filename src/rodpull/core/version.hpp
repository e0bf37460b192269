#pragma once
/// \file Build provenance, written into every run.json.
namespace rodpull {
const char* version();     ///< semantic version of this build
const char* git_commit();  ///< short commit id of the source tree ("-dirty" if modified)
const char* compiler();    ///< compiler id and version
}  // namespace rodpull

#pragma once
/// \file Version.hpp
/// granshear's version and the git commit it was configured from, recorded in every output.
/// CMake defines both for the targets that write outputs; elsewhere they read "unknown".

#ifndef GRANSHEAR_VERSION
#define GRANSHEAR_VERSION "unknown"
#endif
#ifndef GRANSHEAR_GIT_COMMIT
#define GRANSHEAR_GIT_COMMIT "unknown"
#endif

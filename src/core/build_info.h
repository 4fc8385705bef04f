#pragma once
// The build's provenance: the git commit of the checkout when CMake configured it
// (core/build_info.cpp.in), recorded with every stage run (issue 26).

namespace rovernav {

// `git describe --always --dirty --abbrev=12` at configure time; "unknown" outside a git checkout.
const char* GitCommit();

}  // namespace rovernav

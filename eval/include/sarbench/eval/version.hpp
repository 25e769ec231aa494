#pragma once
// Build identity, generated at build time by cmake/GenerateVersion.cmake.

namespace sarbench {

const char* version();
const char* git_commit();
const char* build_type();
const char* compiler();
const char* compiler_flags();

}  // namespace sarbench

// How this copy of the library was built: version, source commit, build type
// and the compile options that change what the binaries do or how fast they
// run. The values are fixed when CMake configures the build.
//
//   std::cout << ste::VersionText("ste_fit");   // what `ste_fit --version` prints
#pragma once

#include <string>

namespace ste {

struct BuildInformation {
  const char* version;     // the project version (CMake PROJECT_VERSION)
  const char* git_commit;  // `git describe --always --dirty` when configured, "unknown" outside a checkout
  const char* build_type;  // Release, Debug, RelWithDebInfo, ...
  const char* compiler;    // compiler id and version
  const char* cxx_flags;   // CMAKE_CXX_FLAGS plus those of the build type
  bool native_arch;        // compiled with -march=native (STE_NATIVE_ARCH)
  bool sanitizers;         // AddressSanitizer and UndefinedBehaviorSanitizer (STE_SANITIZE)
  bool openmp;             // the sampler's gradient can run over blocks of flights in parallel
};

const BuildInformation& BuildInfo();

// A few lines for `--version`: "<tool> <version>" then one "key: value" line
// per field of BuildInfo(), ending in a newline.
std::string VersionText(const std::string& tool);

}  // namespace ste

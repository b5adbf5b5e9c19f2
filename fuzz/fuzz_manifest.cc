// libFuzzer target: the manifest reader. The input is written to a manifest file in a private
// scratch directory that also holds two trajectory files (a.csv, sub/b.csv), so that listed
// paths can resolve. Documented failure: io::DataError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "ste/io/manifest.h"

namespace {

namespace fs = std::filesystem;

const fs::path& Scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("ste_fuzz_manifest." + std::to_string(::getpid()));
    fs::create_directories(d / "sub");
    std::ofstream(d / "a.csv") << "timestamp,altitude,groundspeed\n0,1000,200\n";
    std::ofstream(d / "sub" / "b.csv") << "timestamp,altitude,groundspeed\n0,1000,200\n";
    return d;
  }();
  return dir;
}

struct Cleanup {
  ~Cleanup() {
    std::error_code ec;
    fs::remove_all(Scratch(), ec);
  }
} cleanup;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path manifest = Scratch() / "manifest.csv";
  {
    std::ofstream out(manifest, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    for (const auto& f : ste::io::ReadManifest(manifest.string()))
      if (f.path.empty() || f.line < 2) std::abort();
  } catch (const ste::io::DataError&) {
  }
  try {
    (void)ste::io::ListInputs({manifest.string()});
  } catch (const ste::io::DataError&) {
  }
  return 0;
}

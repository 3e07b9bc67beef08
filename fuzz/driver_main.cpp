// Replay driver: a main() for the fuzz targets when they are built without libFuzzer (gcc,
// CTest). Runs LLVMFuzzerTestOneInput once on every file named on the command line; a
// directory is walked recursively, in sorted order, skipping dot-files (.gitkeep). Each input
// is copied into a buffer of exactly its size, so a one-byte over-read trips ASan.
// Exit status: 0 when every input ran, 2 when a path is missing or unreadable (a target that
// finds a bug aborts or traps by itself).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace fs = std::filesystem;

static bool run_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) {
    std::fprintf(stderr, "cannot read %s\n", p.string().c_str());
    return false;
  }
  std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::unique_ptr<uint8_t[]> copy(new uint8_t[bytes.size()]);  // exact size, even for 0 bytes
  std::copy(bytes.begin(), bytes.end(), copy.get());
  std::fprintf(stderr, "running %s (%zu bytes)\n", p.string().c_str(), bytes.size());
  LLVMFuzzerTestOneInput(copy.get(), bytes.size());
  return true;
}

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  size_t ran = 0;
  bool ok = true;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> files;
      for (fs::recursive_directory_iterator it(arg, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec) && it->path().filename().string().rfind('.', 0) != 0) files.push_back(it->path());
      if (ec) {
        std::fprintf(stderr, "cannot walk %s: %s\n", argv[i], ec.message().c_str());
        ok = false;
      }
      std::sort(files.begin(), files.end());
      for (const auto& p : files) ran += run_file(p) ? 1 : (ok = false, 0);
    } else if (fs::exists(arg, ec)) {
      ran += run_file(arg) ? 1 : (ok = false, 0);
    } else {
      std::fprintf(stderr, "no such file or directory: %s\n", argv[i]);
      ok = false;
    }
  }
  std::printf("%s: ran %zu inputs\n", argc > 0 ? argv[0] : "fuzz", ran);
  return ok ? 0 : 2;
}

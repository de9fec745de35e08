// Where the running dcservo finds its Python plotting code: relative to its
// own install prefix (the binary is <prefix>/<bindir>/dcservo, the package
// <prefix>/<python dir>/dcservo), so an installed or unpacked copy uses its
// own files wherever it lives.
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "dcservo/paper/paper.hpp"
#include "dcservo_install_layout.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

namespace {

bool has_plot(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / "dcservo" / "plot.py", ec);
}

}  // namespace

fs::path python_package_dir() {
  if (const char* env = std::getenv("DCSERVO_PYTHON_PATH"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path exe_dir = exe.parent_path();
    fs::path prefix = exe_dir;
    for (const auto& part : fs::path(DCSERVO_INSTALL_BINDIR))
      if (!part.empty()) prefix = prefix.parent_path();
    if (has_plot(prefix / DCSERVO_INSTALL_PYTHONDIR)) return prefix / DCSERVO_INSTALL_PYTHONDIR;
    if (has_plot(exe_dir / "python")) return exe_dir / "python";  // the build tree
  }
  return DCSERVO_SOURCE_PYTHON_DIR;
}

}  // namespace dcservo::io

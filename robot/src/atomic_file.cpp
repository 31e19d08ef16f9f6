#include "avsa/robot/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "avsa/robot/error.hpp"

namespace avsa {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

std::string errnoText() {
  return std::strerror(errno);
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::span<const unsigned char> bytes) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) {
    throw Error(path.string() + ": cannot write: directory " + dir.string() + " does not exist");
  }
  // A unique temporary name in the same directory, so that the rename stays on one filesystem.
  std::string name = path.filename().string();
  name.insert(0, 1, '.');
  name.append(".XXXXXX");
  std::string tmpl = (dir / name).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw Error(path.string() + ": cannot create a temporary file: " + errnoText());
  const fs::path tmp = tmpl;
  std::unique_ptr<std::FILE, FileCloser> f(::fdopen(fd, "wb"));
  if (!f) {
    ::close(fd);
    fs::remove(tmp);
    throw Error(path.string() + ": cannot open a temporary file: " + errnoText());
  }
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f.get()) == bytes.size() &&
                  std::fflush(f.get()) == 0 && ::fsync(fd) == 0;
  const std::string why = ok ? std::string() : errnoText();
  const bool closed = std::fclose(f.release()) == 0;
  if (!ok || !closed) {
    fs::remove(tmp);
    throw Error(path.string() + ": write failed: " + (why.empty() ? errnoText() : why));
  }
  // mkstemp creates 0600; give the file the usual permissions for outputs.
  fs::permissions(tmp, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                           fs::perms::others_read);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp);
    throw Error(path.string() + ": cannot replace the file: " + ec.message());
  }
}

void writeFileAtomically(const std::filesystem::path& path, std::string_view text) {
  writeFileAtomically(path,
                      std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

}  // namespace avsa

#include "shoal/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "shoal/usage_error.hpp"

namespace shoal {

void check_output_path(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string cannot = "cannot write " + what + " '" + path + "': ";
  if (path.empty()) throw UsageError(cannot + "the name is empty");
  const fs::path parent = fs::path(path).parent_path();
  const std::string folder = parent.empty() ? "." : parent.string();
  std::error_code error;
  if (!fs::exists(folder, error)) throw UsageError(cannot + "no such folder '" + folder + "'");
  if (!fs::is_directory(folder, error)) throw UsageError(cannot + "'" + folder + "' is not a folder");
  if (fs::is_directory(path, error)) throw UsageError(cannot + "it is a folder");
  // The file is made under a temporary name in its folder, then renamed: the folder must let us.
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw UsageError(cannot + std::strerror(errno) + " in folder '" + folder + "'");
}

void write_text_file(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  auto fail = [&](const std::string& doing) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot " + doing + " '" + path + "': " + std::strerror(error));
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) fail("write");
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      fail("write");
    }
    written += std::size_t(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("sync");
  }
  ::close(fd);
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail("rename the temporary file to");
}

}  // namespace shoal

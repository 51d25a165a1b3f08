#include "engine/file_write.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "engine/error.h"

namespace engine {

void writeFileAtomically(const std::string& path, std::string_view bytes) {
  std::string tmpl = path + ".tmp-XXXXXX";
  int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw IoError(path, std::string("cannot create a temporary file: ") + std::strerror(errno));
  auto abandon = [&](const std::string& problem) {
    ::close(fd);
    ::unlink(tmpl.c_str());
    throw IoError(path, problem);
  };
  ::fchmod(fd, 0644);
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) abandon(std::string("write failed: ") + std::strerror(errno));
    done += size_t(n);
  }
  if (::close(fd) != 0) {
    int e = errno;
    ::unlink(tmpl.c_str());
    throw IoError(path, std::string("write failed: ") + std::strerror(e));
  }
  if (::rename(tmpl.c_str(), path.c_str()) != 0) {
    int e = errno;
    ::unlink(tmpl.c_str());
    throw IoError(path, std::string("cannot rename the temporary file into place: ") + std::strerror(e));
  }
}

}  // namespace engine

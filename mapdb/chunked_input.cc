#include "mapdb/chunked_input.h"

#include <sys/stat.h>

#include <algorithm>

namespace rl::mapdb {

Status ChunkedSource::Open() {
  if (!input_.is_file) {
    bytes_total_ = static_cast<int64_t>(input_.text.size());
    return Status::Ok();
  }
  file_.open(input_.path, std::ios::binary);
  if (!file_) return NotFoundError("cannot open '" + input_.path + "'");
  struct stat st {};
  if (::stat(input_.path.c_str(), &st) == 0) bytes_total_ = static_cast<int64_t>(st.st_size);
  return Status::Ok();
}

size_t ChunkedSource::Append(size_t chunk, std::string* buf) {
  if (!status_.ok()) return 0;
  chunk = std::max<size_t>(1, chunk);
  size_t n = 0;
  if (input_.is_file) {
    const size_t old_size = buf->size();
    buf->resize(old_size + chunk);
    file_.read(&(*buf)[old_size], static_cast<std::streamsize>(chunk));
    n = static_cast<size_t>(file_.gcount());
    buf->resize(old_size + n);
    if (file_.bad()) status_ = DataLossError("cannot read '" + input_.path + "'");
  } else {
    const size_t at = static_cast<size_t>(bytes_read_);
    n = std::min(chunk, input_.text.size() - at);
    buf->append(input_.text.data() + at, n);
  }
  bytes_read_ += static_cast<int64_t>(n);
  return n;
}

}  // namespace rl::mapdb

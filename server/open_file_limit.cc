#include "server/open_file_limit.h"

#include <sys/resource.h>

namespace mspddp::server {

OpenFileLimit RaiseOpenFileLimit() {
  OpenFileLimit out;
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return out;
  out.before = out.after = static_cast<long long>(limit.rlim_cur);
  out.hard = static_cast<long long>(limit.rlim_max);
  if (limit.rlim_cur >= limit.rlim_max) return out;
  limit.rlim_cur = limit.rlim_max;
  if (setrlimit(RLIMIT_NOFILE, &limit) == 0) out.after = static_cast<long long>(limit.rlim_cur);
  return out;
}

long long OpenFileSoftLimit() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return -1;
  return static_cast<long long>(limit.rlim_cur);
}

}  // namespace mspddp::server

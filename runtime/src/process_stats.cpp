#include "ffvo/runtime/process_stats.h"

#include <sys/resource.h>

namespace ffvo {

double peak_rss_mib() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return double(u.ru_maxrss) / 1024.0;  // Linux reports KiB
}

}  // namespace ffvo

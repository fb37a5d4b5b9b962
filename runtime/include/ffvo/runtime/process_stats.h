// What this process has used so far, for the benchmarks' and commands' reports.
#pragma once

namespace ffvo {

// Peak resident set size of this process, MiB (Linux: getrusage's ru_maxrss, the kernel's
// VmHWM); 0 where the call fails.
double peak_rss_mib();

}  // namespace ffvo

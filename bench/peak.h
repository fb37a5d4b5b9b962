// The benchmarks' in-process peak: a thin wrapper over the runtime's peak module
// (ffvo/runtime/peak.h: register-only loops for every instruction family the kernels use, in
// per-ISA files, chosen at run time), so that the bench executables and `ffvo bench` measure
// with the same loops.
#pragma once
#include "ffvo/runtime/peak.h"

namespace ffvo_bench {

using ffvo::PeakKind;
using ffvo::measure_peak;
using ffvo::peak_available;
using ffvo::peak_for_attention;
using ffvo::peak_for_gemm;
using ffvo::peak_for_kernel;
using ffvo::peak_kind_instructions;
using ffvo::peak_kind_name;
using ffvo::peak_ops_per_instr;
using ffvo::run_peak_loop;

}  // namespace ffvo_bench

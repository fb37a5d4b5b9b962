#include "ffvo/model/run_defaults.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ffvo/quant/blob_writer.h"
#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

int parse_int(const std::string& v, const std::string& what, const char* key) {
  errno = 0;
  char* end = nullptr;
  long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno == ERANGE || x < -1000000 || x > 1000000)
    throw Error(what + ": " + key + " '" + v + "' is not an integer");
  return int(x);
}

double parse_real(const std::string& v, const std::string& what, const char* key) {
  char* end = nullptr;
  double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x))
    throw Error(what + ": " + key + " '" + v + "' is not a number");
  return x;
}

std::string shortest(double x) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

}  // namespace

void check_run_defaults(const RunDefaults& d, const std::string& what, int patch) {
  if (d.input_width) {
    int w = *d.input_width;
    if (w < 1 || w > 16384)
      throw Error(what + ": " + kBlobKeyNativeWidth + " " + std::to_string(w) + " is outside 1..16384");
    if (patch > 0 && w % patch != 0)
      throw Error(what + ": " + kBlobKeyNativeWidth + " " + std::to_string(w) +
                  " is not a multiple of the patch size " + std::to_string(patch));
  }
  if (d.chunk && (*d.chunk < 2 || *d.chunk > 100000))
    throw Error(what + ": " + kBlobKeyDefaultChunk + " " + std::to_string(*d.chunk) + " is outside 2..100000");
  if (d.overlap && *d.overlap < 0)
    throw Error(what + ": " + kBlobKeyDefaultOverlap + " " + std::to_string(*d.overlap) + " is negative");
  if (d.chunk && d.overlap && *d.overlap > *d.chunk / 2)
    throw Error(what + ": " + kBlobKeyDefaultOverlap + " " + std::to_string(*d.overlap) +
                " is more than half of " + kBlobKeyDefaultChunk + " " + std::to_string(*d.chunk));
  if (d.conf && !(*d.conf >= 0.0 && *d.conf < 1.0))
    throw Error(what + ": " + kBlobKeyDefaultConf + " " + shortest(*d.conf) + " is outside [0, 1)");
}

RunDefaults read_run_defaults(const Blob& blob) {
  const std::string& what = blob.path();
  RunDefaults d;
  if (const std::string* v = blob.find_meta(kBlobKeyNativeWidth)) d.input_width = parse_int(*v, what, kBlobKeyNativeWidth);
  if (const std::string* v = blob.find_meta(kBlobKeyDefaultChunk)) d.chunk = parse_int(*v, what, kBlobKeyDefaultChunk);
  if (const std::string* v = blob.find_meta(kBlobKeyDefaultOverlap)) d.overlap = parse_int(*v, what, kBlobKeyDefaultOverlap);
  if (const std::string* v = blob.find_meta(kBlobKeyDefaultConf)) d.conf = parse_real(*v, what, kBlobKeyDefaultConf);
  int patch = 0;
  if (blob.find_meta(kBlobKeyConfig)) {
    Json cfg = blob.meta_json(kBlobKeyConfig);
    const Json* p = cfg.find("patch_size");
    if (p && p->is_number()) patch = int(p->as_number());
  }
  check_run_defaults(d, what, patch);
  return d;
}

std::vector<std::pair<std::string, std::string>> run_defaults_kv(const RunDefaults& d) {
  std::vector<std::pair<std::string, std::string>> kv;
  if (d.input_width) kv.emplace_back(kBlobKeyNativeWidth, std::to_string(*d.input_width));
  if (d.chunk) kv.emplace_back(kBlobKeyDefaultChunk, std::to_string(*d.chunk));
  if (d.overlap) kv.emplace_back(kBlobKeyDefaultOverlap, std::to_string(*d.overlap));
  if (d.conf) kv.emplace_back(kBlobKeyDefaultConf, shortest(*d.conf));
  return kv;
}

void add_run_defaults(quant::BlobWriter& w, const RunDefaults& d) {
  for (const auto& kv : run_defaults_kv(d)) w.set_meta(kv.first, kv.second);
}

RunDefaults merge_run_defaults(const RunDefaults& over, const RunDefaults& base) {
  RunDefaults r = base;
  if (over.input_width) r.input_width = over.input_width;
  if (over.chunk) r.chunk = over.chunk;
  if (over.overlap) r.overlap = over.overlap;
  if (over.conf) r.conf = over.conf;
  return r;
}

}  // namespace ffvo::model

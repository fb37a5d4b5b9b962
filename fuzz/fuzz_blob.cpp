// libFuzzer target: ffvo::Blob must turn any input into either a valid blob or an ffvo::Error.
// Each input is tried as given and with its two checksums recomputed, so that mutations reach
// the directory and companion checks instead of stopping at the CRCs.
// FFVO_FUZZ_BLOB_SUBSET="IN.ffvo OUT.ffvo" writes a small seed instead: IN's metadata and its
// first few small tensors (a quantized one with its scale among them), through quant::BlobWriter
// - a valid blob of a few kB, where the real converted model is 725 kB (2 exec/s in ASan).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "ffvo/runtime/blob.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "ffvo/quant/blob_writer.h"
#include "fuzz_input_file.h"

namespace {

uint64_t get64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}

void fix_checksums(std::vector<uint8_t>& b) {
  if (b.size() < ffvo::kBlobHeaderSize) return;
  uint64_t sec[3][2] = {{get64(&b[48]), get64(&b[56])}, {get64(&b[32]), get64(&b[40])},
                        {get64(&b[64]), get64(&b[72])}};
  uint32_t c = 0;
  for (auto& s : sec) {
    if (s[0] > b.size() || s[1] > b.size() - s[0]) return;
    c = ffvo::crc32c(&b[s[0]], s[1], c);
  }
  put32(&b[104], c);
  put32(&b[124], ffvo::crc32c(b.data(), 124));
}

void open_and_walk(const std::vector<uint8_t>& bytes) {
  FuzzInputFile f(bytes.data(), bytes.size());
  if (!f.ok()) return;
  try {
    ffvo::Blob blob(f.path());
    volatile uint64_t sink = 0;
    for (const auto& t : blob.tensors()) {
      if (t.size) sink = sink + static_cast<const uint8_t*>(t.data)[t.size - 1];
      if (const auto* s = blob.scale_of(t)) sink = sink + s->size;
      try {
        blob.verify(t);
      } catch (const ffvo::Error&) {
      }
    }
    for (const auto& kv : blob.metadata()) sink = sink + kv.second.size();
    try {
      blob.meta_json(ffvo::kBlobKeyConfig);
    } catch (const ffvo::Error&) {
    }
  } catch (const ffvo::Error&) {
    // the expected outcome for damaged input
  }
}

void write_subset(const std::string& in, const std::string& out) {
  ffvo::Blob b(in);
  ffvo::quant::BlobWriter w;
  for (const auto& kv : b.metadata()) w.set_meta(kv.first, kv.second);
  auto spec = [](const ffvo::BlobTensor& t, const ffvo::Blob& blob) {
    ffvo::quant::BlobTensorSpec s(t.name, t.dtype, std::vector<int64_t>(t.dims, t.dims + t.ndim), t.layout);
    if (const auto* sc = blob.scale_of(t)) s.scale_tensor = sc->name;
    if (const auto* z = blob.zero_point_of(t)) s.zero_point_tensor = z->name;
    s.group_size = t.group_size;
    return s;
  };
  size_t kept = 0;
  bool quantized = false;
  for (const auto& t : b.tensors()) {
    const auto* sc = b.scale_of(t);
    if (t.size > 2048 || b.zero_point_of(t) || w.has_tensor(t.name)) continue;
    if (!sc && kept >= 3) continue;
    if (sc && (quantized || sc->size > 2048)) continue;
    w.add_copy(spec(t, b), t.data, t.size);
    if (sc) {
      if (!w.has_tensor(sc->name)) w.add_copy(spec(*sc, b), sc->data, sc->size);
      quantized = true;
    }
    if (++kept >= 4 && quantized) break;
  }
  std::printf("fuzz_blob: %s: %zu of %zu tensors, %llu bytes\n", out.c_str(), w.n_tensors(), b.n_tensors(),
              (unsigned long long)w.write(out));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* spec = std::getenv("FFVO_FUZZ_BLOB_SUBSET")) {
    std::istringstream ss(spec);
    std::string in, out;
    ss >> in >> out;
    write_subset(in, out);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> b(data, data + size);
  open_and_walk(b);
  if (size >= 8) std::memcpy(b.data(), ffvo::kBlobMagic, 8);
  fix_checksums(b);
  open_and_walk(b);
  return 0;
}

// libFuzzer target: the safetensors reader must turn any input into tensors it can read or an
// ffvo::Error. Inputs are tried as given and with a correct 8-byte length prefix added, so that
// mutations exercise the JSON header checks.
#include <vector>

#include "ffvo/quant/safetensors.h"
#include "ffvo/runtime/error.h"
#include "fuzz_input_file.h"

namespace {

void open_and_read(const std::vector<uint8_t>& bytes) {
  FuzzInputFile f(bytes.data(), bytes.size());
  if (!f.ok()) return;
  try {
    ffvo::quant::SafetensorsFile st(f.path(), /*allow_other_dtypes=*/true);
    for (const auto& t : st.tensors()) {
      if (!t.supported || t.numel() > (1 << 20)) continue;
      std::vector<float> out(size_t(t.numel()));
      st.read_f32(t, out.data());
    }
  } catch (const ffvo::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> b(data, data + size);
  open_and_read(b);
  // Treat the input as "JSON header + data": prefix the header length (the first half).
  std::vector<uint8_t> p(8);
  uint64_t n = size / 2;
  for (int i = 0; i < 8; ++i) p[size_t(i)] = uint8_t(n >> (8 * i));
  p.insert(p.end(), data, data + size);
  open_and_read(p);
  return 0;
}

// Per-layer quantization sensitivity (model/include/ffvo/model/sensitivity.h).
#include "ffvo/model/sensitivity.h"

#include <cmath>
#include <map>
#include <random>

#include "ffvo/quant/formats.h"
#include "ffvo/quant/int8.h"
#include "ffvo/runtime/error.h"

namespace ffvo::model {
namespace {

// Running sums for one layer's ErrorStats over several calls.
struct Acc {
  std::string format;
  double dot = 0, rr = 0, tt = 0, sq = 0, max_abs = 0, ref_max = 0;
  int64_t n = 0, nonfinite = 0;
  void add(const float* ref, const float* test, int64_t n_el) {
    for (int64_t i = 0; i < n_el; ++i) {
      double r = ref[i], t = test[i];
      if (!std::isfinite(t) && std::isfinite(r)) { ++nonfinite; continue; }
      dot += r * t; rr += r * r; tt += t * t;
      double e = std::fabs(r - t);
      sq += e * e;
      max_abs = std::max(max_abs, e);
      ref_max = std::max(ref_max, std::fabs(r));
    }
    n += n_el;
  }
  quant::ErrorStats stats() const {
    quant::ErrorStats s;
    s.n = n;
    s.cosine = (rr == 0 && tt == 0) ? 1.0 : (rr == 0 || tt == 0) ? 0.0 : dot / std::sqrt(rr * tt);
    s.max_abs = max_abs;
    s.max_rel = ref_max > 0 ? max_abs / ref_max : (max_abs > 0 ? 1e30 : 0.0);
    s.rmse = n ? std::sqrt(sq / double(n)) : 0.0;
    s.ref_max_abs = ref_max;
    s.n_nonfinite = nonfinite;
    return s;
  }
};

WeightType weight_type_of(const std::string& fmt) {
  if (fmt == "s8") return WeightType::S8;
  if (fmt == "bf16") return WeightType::BF16;
  if (fmt == "f16") return WeightType::F16;
  return WeightType::F32;
}

}  // namespace

SensitivityInput synthetic_frames(int t, int height, int width, uint32_t seed) {
  SensitivityInput in;
  in.t = t;
  in.height = height;
  in.width = width;
  in.frames.resize(size_t(t) * 3 * height * width);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  float fy[3], fx[3], ph[3];
  for (int c = 0; c < 3; ++c) {
    fy[c] = 0.05f + 0.25f * u(rng);
    fx[c] = 0.05f + 0.25f * u(rng);
    ph[c] = 6.28f * u(rng);
  }
  for (int f = 0; f < t; ++f)
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
          float v = 0.5f + 0.35f * std::sin(fy[c] * y + fx[c] * (x + 3.0f * f) + ph[c]) +
                    0.05f * (u(rng) - 0.5f);
          v = std::min(1.0f, std::max(0.0f, v));
          in.frames[((size_t(f) * 3 + c) * height + y) * width + x] = std::round(v * 255) / 255;
        }
  return in;
}

quant::SensitivityReport layer_sensitivity(Model& net, const SensitivityInput& in, Precision p,
                                           const ConvertOptions& opts) {
  const Blob& blob = net.weights().blob();
  std::map<std::string, PackedLinear> quantized;
  std::map<std::string, Acc> acc;
  std::vector<std::string> order;
  std::vector<float> y_ref, y_q;
  ThreadPool* pool = &ThreadPool::global();

  LinearObserver obs = [&](const Linear& layer, const float* x, int64_t ldx, int64_t rows,
                           const float*, int64_t) {
    auto it = quantized.find(layer.name);
    if (it == quantized.end()) {
      const std::string fmt = layer_format(layer.name, p, opts);
      const BlobTensor& w = blob.get(layer.name + ".weight");
      if (w.dtype != DType::F32 || !w.row_major())
        throw file_error(blob.path(), "the sensitivity report needs an unpacked f32 blob (tensor '" +
                                          w.name + "' is " + dtype_name(w.dtype) + " " + w.layout + ")");
      const BlobTensor* bt = blob.find(layer.name + ".bias");
      const float* bias = bt ? static_cast<const float*>(bt->data) : nullptr;
      const float* wf = static_cast<const float*>(w.data);
      const int64_t n = layer.n(), k = layer.k();
      const WeightType wt = weight_type_of(fmt);
      PackedLinear pk;
      if (wt == WeightType::S8) {
        quant::Int8Weights q = quant::quantize_per_channel_s8(w.name, wf, n, k);
        pk = pack_linear(wt, q.q.data(), n, k, q.scale.data(), bias, pool);
      } else if (wt == WeightType::BF16 || wt == WeightType::F16) {
        std::vector<uint16_t> h(size_t(n * k));
        if (wt == WeightType::BF16) quant::f32_to_bf16(wf, h.data(), h.size());
        else quant::f32_to_f16(wf, h.data(), h.size());
        pk = pack_linear(wt, h.data(), n, k, nullptr, bias, pool);
      } else {
        pk = pack_linear(wt, wf, n, k, nullptr, bias, pool);
      }
      it = quantized.emplace(layer.name, std::move(pk)).first;
      acc[layer.name].format = fmt;
      order.push_back(layer.name);
    }
    const int64_t n = layer.n();
    y_ref.resize(size_t(rows * n));
    y_q.resize(size_t(rows * n));
    linear(x, ldx, rows, layer.w, y_ref.data(), n, Epilogue{}, pool);
    linear(x, ldx, rows, it->second, y_q.data(), n, Epilogue{}, pool);
    acc[layer.name].add(y_ref.data(), y_q.data(), rows * n);
  };
  RunOptions ro;
  ro.observer = &obs;
  net.run(in.frames.data(), in.t, in.height, in.width, ro);
  quant::SensitivityReport rep;
  for (const auto& name : order) rep.add(name, acc[name].format, acc[name].stats());
  return rep;
}

void add_output_rows(quant::SensitivityReport* rep, const std::string& format,
                     const ChunkOutput& ref, const ChunkOutput& test) {
  auto row = [&](const char* name, const std::vector<float>& a, const std::vector<float>& b) {
    if (a.empty() || a.size() != b.size()) return;
    rep->add(name, format, quant::compare(a.data(), b.data(), a.size()));
  };
  auto flat = [](const std::vector<Pose>& p) {
    std::vector<float> v;
    for (const auto& m : p) v.insert(v.end(), m.begin(), m.end());
    return v;
  };
  row("out.local_points", ref.local_points, test.local_points);
  row("out.conf", ref.conf, test.conf);
  row("out.world_points", ref.world_points, test.world_points);
  row("out.poses", flat(ref.poses), flat(test.poses));
  row("out.pi3_poses", flat(ref.pi3_poses), flat(test.pi3_poses));
}

}  // namespace ffvo::model

#include "ffvo/quant/blob_rewrite.h"

#include "ffvo/quant/blob_writer.h"
#include "ffvo/runtime/blob.h"

namespace ffvo::quant {

uint64_t rewrite_blob_metadata(const std::string& in_path, const std::string& out_path,
                               const std::vector<std::pair<std::string, std::string>>& set) {
  BlobOpenOptions oo;
  oo.verify_data = true;
  Blob in(in_path, oo);  // stays mapped until write() returns: the tensors are borrowed from it
  BlobWriter w;
  for (const auto& kv : in.metadata()) w.set_meta(kv.first, kv.second);
  for (const auto& kv : set) w.set_meta(kv.first, kv.second);
  for (const BlobTensor& t : in.tensors()) {
    BlobTensorSpec spec(t.name, t.dtype, std::vector<int64_t>(t.dims, t.dims + t.ndim), t.layout);
    if (t.scale_index != kBlobNoTensor) spec.scale_tensor = in.tensor(t.scale_index).name;
    if (t.zero_index != kBlobNoTensor) spec.zero_point_tensor = in.tensor(t.zero_index).name;
    spec.group_size = t.group_size;
    w.add_borrowed(spec, t.data, size_t(t.size));
  }
  return w.write(out_path);
}

}  // namespace ffvo::quant

// The settings a model was trained for (input width, chunk, overlap, map confidence threshold),
// stored as KV metadata in its .ffvo blob by `ffvo convert` or `ffvo defaults`, so that `ffvo run`
// uses them when the user names none (docs/blob_format.md "Run defaults"). Every key is optional:
// a blob without them (every blob written before these keys existed) still loads, and the
// caller falls back to its own built-in defaults.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ffvo {
class Blob;
}
namespace ffvo::quant {
class BlobWriter;
}

namespace ffvo::model {

// KV keys (values are decimal text, e.g. "224", "0.03").
constexpr const char* kBlobKeyNativeWidth = "native_input_width";
constexpr const char* kBlobKeyDefaultChunk = "default_chunk";
constexpr const char* kBlobKeyDefaultOverlap = "default_overlap";
constexpr const char* kBlobKeyDefaultConf = "default_conf_threshold";

struct RunDefaults {
  std::optional<int> input_width;  // network input width the model was trained at (multiple of the patch)
  std::optional<int> chunk;        // frames per chunk (>= 2)
  std::optional<int> overlap;      // frames shared by consecutive chunks (0 .. chunk/2)
  std::optional<double> conf;      // map filter: keep pixels with sigmoid(confidence) above it, [0, 1)
  bool any() const { return input_width || chunk || overlap || conf; }
};

// Range checks; throws ffvo::Error "<what>: <key> <problem>". `patch` > 0 also checks that the
// width is a multiple of it.
void check_run_defaults(const RunDefaults& d, const std::string& what, int patch = 0);

// Reads the keys that are present; a present key with a bad value throws naming the blob's file
// and the key. Checked against the blob's patch size when its config says one.
RunDefaults read_run_defaults(const Blob& blob);

// The KV pairs for the fields that are set, in a fixed order (what the writers store). The
// confidence is written with the fewest digits that read back to the same double.
std::vector<std::pair<std::string, std::string>> run_defaults_kv(const RunDefaults& d);
void add_run_defaults(quant::BlobWriter& w, const RunDefaults& d);

// Fields of `over` where set, else those of `base`.
RunDefaults merge_run_defaults(const RunDefaults& over, const RunDefaults& base);

}  // namespace ffvo::model

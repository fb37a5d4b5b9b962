// A copy of a .ffvo blob with some KV metadata set, everything else as it was: every tensor's
// bytes, dtype, shape, layout tag, companions and order are carried over unchanged (the data is
// checked against its crc32c first, so damage is refused rather than copied). Written through
// BlobWriter, i.e. to a temporary name and renamed: out_path may be in_path (an in-place update
// that a crash leaves either old or new, never half-written).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ffvo::quant {

// `set`: keys added (or replaced, keeping their place) in the copy's metadata. Returns the size
// of the written file. Throws ffvo::Error naming the file on a damaged or unreadable input.
uint64_t rewrite_blob_metadata(const std::string& in_path, const std::string& out_path,
                               const std::vector<std::pair<std::string, std::string>>& set);

}  // namespace ffvo::quant

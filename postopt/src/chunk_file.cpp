// One chunk file (.ffc): an 16-byte preamble, a JSON header describing every section, then the
// sections, each 64-byte aligned and checksummed. Layout in docs/long_horizon.md.
#include <cmath>
#include <cstring>
#include <limits>

#include "ffvo/postopt/chunk_store.h"
#include "ffvo/runtime/atomic_file.h"
#include "ffvo/runtime/crc32c.h"
#include "ffvo/runtime/error.h"
#include "ffvo/runtime/half.h"
#include "ffvo/runtime/json.h"
#include "ffvo/runtime/mapped_file.h"

namespace ffvo::postopt {
namespace {

constexpr char kMagic[8] = {'F', 'F', 'V', 'O', 'C', 'H', 'K', '1'};
constexpr size_t kPreamble = 16;  // magic, u32 header bytes, u32 header crc
constexpr size_t kAlign = 64;

size_t align_up(size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

struct Section {
  std::string name, dtype;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;
};

template <class T>
std::vector<uint8_t> as_bytes(const T* p, size_t n) {
  std::vector<uint8_t> b(n * sizeof(T));
  if (n) std::memcpy(b.data(), p, b.size());
  return b;
}

uint32_t read_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

void put_u32(std::string* s, uint32_t v) { s->append(reinterpret_cast<const char*>(&v), 4); }

// A header size that must fit the int the struct holds (4294967298 used to be read as 2).
int header_int(const Json& hdr, const char* key) {
  const int64_t v = hdr.get_int(key);
  if (v < 0 || v > std::numeric_limits<int>::max())
    throw Error(std::string("key '") + key + "': " + std::to_string(v) + " is out of range");
  return int(v);
}

size_t dtype_size(const std::string& d) {
  if (d == "f64" || d == "i64") return 8;
  if (d == "f32") return 4;
  if (d == "f16") return 2;
  if (d == "u8") return 1;
  return 0;
}

}  // namespace

const char* chunk_kind_name(ChunkKind k) { return k == ChunkKind::kLoop ? "loop" : "chunk"; }

Eigen::Vector3d ChunkData::world_point(size_t f, size_t p) const {
  const float* x = &points[(f * pixels() + p) * 3];
  return poses[f] * Eigen::Vector3d(x[0], x[1], x[2]);
}

void ChunkData::validate(const std::string& what) const {
  size_t n = frames.size();
  auto fail = [&](const std::string& m) { return Error(what + ": " + m); };
  if (n == 0) throw fail("chunk has no frames");
  if (poses.size() != n)
    throw fail(std::to_string(poses.size()) + " poses for " + std::to_string(n) + " frames");
  if (height <= 0 || width <= 0) throw fail("point-map size must be positive");
  if (feature_dim <= 0) throw fail("feature_dim must be positive");
  if (features.size() != n * size_t(feature_dim))
    throw fail("features hold " + std::to_string(features.size()) + " values, expected " +
               std::to_string(n * size_t(feature_dim)));
  if (!points.empty() && points.size() != n * pixels() * 3)
    throw fail("points hold " + std::to_string(points.size()) + " values, expected " +
               std::to_string(n * pixels() * 3));
  if (!conf_logits.empty() && conf_logits.size() != n * pixels())
    throw fail("conf_logits hold " + std::to_string(conf_logits.size()) + " values, expected " +
               std::to_string(n * pixels()));
  if (!colors.empty() && colors.size() != n * pixels() * 3)
    throw fail("colors hold " + std::to_string(colors.size()) + " values, expected " +
               std::to_string(n * pixels() * 3));
  for (size_t i = 0; i < n; ++i) {
    if (!poses[i].matrix().allFinite()) throw fail("pose " + std::to_string(i) + " is not finite");
    if (kind == ChunkKind::kSequential && i > 0 && frames[i] <= frames[i - 1])
      throw fail("frame indices must increase within a sequential chunk");
    if (frames[i] < 0) throw fail("negative frame index");
  }
  for (float v : features)
    if (!std::isfinite(v)) throw fail("features contain a non-finite value");
  // Points and confidences may legitimately hold NaN for invalid pixels in some models; the
  // aligner skips non-finite pixels, so they are not rejected here.
}

void write_chunk_file(const std::string& path, const ChunkData& c, PointStorage storage,
                      uint32_t* header_crc) {
  c.validate(path);
  const int64_t n = int64_t(c.n_frames()), h = c.height, w = c.width;
  std::vector<Section> sec;
  std::vector<double> pose_vals(size_t(n) * 16);
  for (int64_t i = 0; i < n; ++i)
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) pose_vals[size_t(i * 16 + r * 4 + k)] = c.poses[size_t(i)].matrix()(r, k);
  sec.push_back({"frames", "i64", {n}, as_bytes(c.frames.data(), c.frames.size())});
  sec.push_back({"poses", "f64", {n, 4, 4}, as_bytes(pose_vals.data(), pose_vals.size())});
  sec.push_back({"features", "f32", {n, c.feature_dim}, as_bytes(c.features.data(), c.features.size())});
  if (!c.points.empty()) {
    if (storage == PointStorage::kF16) {
      std::vector<uint16_t> hp(c.points.size());
      for (size_t i = 0; i < hp.size(); ++i) hp[i] = f32_to_f16(c.points[i]);
      sec.push_back({"points", "f16", {n, h, w, 3}, as_bytes(hp.data(), hp.size())});
    } else {
      sec.push_back({"points", "f32", {n, h, w, 3}, as_bytes(c.points.data(), c.points.size())});
    }
  }
  if (!c.conf_logits.empty())
    sec.push_back({"conf_logits", "f32", {n, h, w}, as_bytes(c.conf_logits.data(), c.conf_logits.size())});
  if (!c.colors.empty()) sec.push_back({"colors", "u8", {n, h, w, 3}, c.colors});

  Json hdr = Json::object();
  hdr["format"] = "ffvo-chunk";
  hdr["version"] = 1;
  hdr["kind"] = chunk_kind_name(c.kind);
  hdr["id"] = (long long)c.id;
  hdr["height"] = c.height;
  hdr["width"] = c.width;
  hdr["feature_dim"] = c.feature_dim;
  Json frames = Json::array();
  for (int64_t f : c.frames) frames.push_back((long long)f);
  hdr["frames"] = frames;
  // Offsets depend on the header length, which depends on the offsets' digits: lay out with
  // generous fixed room for the header, then check it fits.
  Json sections = Json::array();
  size_t body = 0;
  std::vector<size_t> offsets;
  for (const auto& s : sec) {
    offsets.push_back(body);
    body = align_up(body + s.bytes.size());
  }
  std::string hdr_text;
  size_t data_start = 0;
  for (int pass = 0; pass < 2; ++pass) {
    sections = Json::array();
    for (size_t i = 0; i < sec.size(); ++i) {
      Json e = Json::object();
      e["name"] = sec[i].name;
      e["dtype"] = sec[i].dtype;
      Json shape = Json::array();
      for (int64_t d : sec[i].shape) shape.push_back((long long)d);
      e["shape"] = shape;
      e["offset"] = (unsigned long long)(data_start + offsets[i]);
      e["bytes"] = (unsigned long long)sec[i].bytes.size();
      e["crc32c"] = (unsigned long long)crc32c(sec[i].bytes.data(), sec[i].bytes.size());
      sections.push_back(e);
    }
    hdr["sections"] = sections;
    hdr_text = hdr.dump();
    size_t need = align_up(kPreamble + hdr_text.size() + 256);  // room for the offset digits
    if (pass == 0) data_start = need;
    else if (align_up(kPreamble + hdr_text.size()) > data_start)
      throw Error(path + ": internal error laying out the chunk header");
  }
  std::string pre(kMagic, 8);
  put_u32(&pre, uint32_t(hdr_text.size()));
  uint32_t hcrc = crc32c(hdr_text.data(), hdr_text.size());
  put_u32(&pre, hcrc);
  if (header_crc) *header_crc = hcrc;

  AtomicFile out(path);
  out.write(pre);
  out.write(hdr_text);
  std::string pad(data_start - kPreamble - hdr_text.size(), '\0');
  out.write(pad);
  size_t pos = data_start;
  for (size_t i = 0; i < sec.size(); ++i) {
    out.write(sec[i].bytes.data(), sec[i].bytes.size());
    pos += sec[i].bytes.size();
    size_t next = (i + 1 < sec.size()) ? data_start + offsets[i + 1] : align_up(pos);
    if (next > pos) out.write(std::string(next - pos, '\0'));
    pos = next;
  }
  out.commit();
}

ChunkData read_chunk_file(const std::string& path, unsigned parts) {
  MappedFile mf(path);
  const uint8_t* d = mf.data();
  const uint64_t size = mf.size();
  if (size < kPreamble || std::memcmp(d, kMagic, 8) != 0)
    throw file_error(path, "not an FFVO chunk file (bad magic or too short)");
  uint32_t hlen = read_u32(d + 8), hcrc = read_u32(d + 12);
  if (kPreamble + uint64_t(hlen) > size) throw file_error(path, "truncated chunk header");
  if (crc32c(d + kPreamble, hlen) != hcrc) throw file_error(path, "chunk header checksum mismatch (file damaged)");
  Json hdr = Json::parse(reinterpret_cast<const char*>(d + kPreamble), hlen, path + ": header");
  ChunkData c;
  try {
    if (hdr.get_string("format") != "ffvo-chunk" || hdr.get_int("version") != 1)
      throw Error("unsupported chunk format or version");
    std::string kind = hdr.get_string("kind");
    if (kind != "chunk" && kind != "loop") throw Error("unknown chunk kind '" + kind + "'");
    c.kind = kind == "loop" ? ChunkKind::kLoop : ChunkKind::kSequential;
    c.id = hdr.get_int("id");
    c.height = header_int(hdr, "height");
    c.width = header_int(hdr, "width");
    c.feature_dim = header_int(hdr, "feature_dim");
    for (const Json& f : hdr.at("frames").as_array()) c.frames.push_back(f.as_int());
  } catch (const Error& e) {
    throw file_error(path, std::string("bad chunk header: ") + e.what());
  }
  const int64_t n = int64_t(c.frames.size());
  if (n <= 0 || c.height <= 0 || c.width <= 0 || c.feature_dim <= 0)
    throw file_error(path, "bad chunk header: empty or non-positive sizes");
  const int64_t hw = int64_t(c.height) * c.width;
  // Element counts below are n * hw * 3 and n * feature_dim: they must not overflow int64 (the
  // sections' sizes are then checked against the file's).
  if (hw > std::numeric_limits<int64_t>::max() / 3 / n ||
      c.feature_dim > std::numeric_limits<int64_t>::max() / n)
    throw file_error(path, "bad chunk header: sizes too large");
  bool have_poses = false, have_features = false;
  for (const Json& s : hdr.at("sections").as_array()) {
    std::string name = s.get_string("name"), dtype = s.get_string("dtype");
    uint64_t off = uint64_t(s.get_int("offset")), bytes = uint64_t(s.get_int("bytes"));
    uint32_t crc = uint32_t(s.get_int("crc32c"));
    auto fail = [&](const std::string& m) { return file_error(path, "section '" + name + "': " + m); };
    // The product of the dimensions, kept within the file's size: a shape such as
    // [4294967296, 4294967296] overflowed int64 here (undefined; found writing fuzz_chunk_file).
    int64_t count = 1;
    for (const Json& v : s.at("shape").as_array()) {
      const int64_t dim = v.as_int();
      if (dim < 0) throw fail("negative dimension in the shape");
      if (dim != 0 && count > int64_t(size) / dim) throw fail("shape is larger than the file");
      count *= dim;
    }
    size_t es = dtype_size(dtype);
    if (es == 0) throw fail("unknown dtype '" + dtype + "'");
    if (uint64_t(count) * es != bytes) throw fail("shape and byte count disagree");
    if (off > size || bytes > size - off) throw fail("extends past the end of the file (truncated)");
    bool wanted = name == "frames" || name == "poses" || name == "features" ||
                  (name == "points" && (parts & kChunkPoints)) ||
                  (name == "conf_logits" && (parts & kChunkConf)) ||
                  (name == "colors" && (parts & kChunkColors));
    if (!wanted) continue;
    const uint8_t* p = d + off;
    if (crc32c(p, bytes) != crc) throw fail("checksum mismatch (file damaged)");
    auto expect = [&](int64_t want, const char* dt) {
      if (count != want || dtype != dt) throw fail("unexpected shape or dtype");
    };
    if (name == "frames") {
      expect(n, "i64");
      std::vector<int64_t> fr(static_cast<size_t>(n));
      std::memcpy(fr.data(), p, bytes);
      if (fr != c.frames) throw fail("frame list differs from the header");
    } else if (name == "poses") {
      expect(n * 16, "f64");
      std::vector<double> v(size_t(n) * 16);
      std::memcpy(v.data(), p, bytes);
      c.poses.resize(size_t(n));
      for (int64_t i = 0; i < n; ++i) {
        c.poses[size_t(i)].matrix() = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(&v[size_t(i) * 16]);
      }
      have_poses = true;
    } else if (name == "features") {
      expect(n * c.feature_dim, "f32");
      c.features.resize(size_t(count));
      std::memcpy(c.features.data(), p, bytes);
      have_features = true;
    } else if (name == "points") {
      if (count != n * hw * 3) throw fail("unexpected shape");
      c.points.resize(size_t(count));
      if (dtype == "f32") {
        std::memcpy(c.points.data(), p, bytes);
      } else if (dtype == "f16") {
        for (int64_t i = 0; i < count; ++i) {
          uint16_t hv;
          std::memcpy(&hv, p + 2 * i, 2);
          c.points[size_t(i)] = f16_to_f32(hv);
        }
      } else {
        throw fail("points must be f32 or f16");
      }
    } else if (name == "conf_logits") {
      expect(n * hw, "f32");
      c.conf_logits.resize(size_t(count));
      std::memcpy(c.conf_logits.data(), p, bytes);
    } else if (name == "colors") {
      expect(n * hw * 3, "u8");
      c.colors.assign(p, p + bytes);
    }
  }
  if (!have_poses) throw file_error(path, "section 'poses' is missing");
  if (!have_features) throw file_error(path, "section 'features' is missing");
  if ((parts & kChunkPoints) && c.points.empty()) throw file_error(path, "section 'points' is missing");
  if ((parts & kChunkConf) && c.conf_logits.empty()) throw file_error(path, "section 'conf_logits' is missing");
  // colors are optional: requested but absent simply stays empty.
  c.validate(path);
  return c;
}

}  // namespace ffvo::postopt

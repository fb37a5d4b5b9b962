// Cloud and PLY front ends of the LOD builder. The PLY reader is our own (not Open3D's) because
// it must stream: Open3D reads a whole file into one point cloud.
#include "ffvo/map/lod_cloud.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <vector>

#include "ffvo/runtime/error.h"
#include "ply_types.h"

namespace ffvo::map {

namespace {

// 0..1 -> 0..255, rounded; the PLY path uses the same (in double) so both front ends agree.
uint8_t quantize_unit(double c) {
  const double s = c * 255.0;
  return !(s > 0) ? 0 : s >= 255 ? 255 : uint8_t(std::lround(s));
}
uint8_t clamp_byte(double s) { return !(s > 0) ? 0 : s >= 255 ? 255 : uint8_t(std::lround(s)); }

double load(const uint8_t* p, PlyScalar t) {
  switch (t) {
    case PlyScalar::kI8: return double(int8_t(*p));
    case PlyScalar::kU8: return double(*p);
    case PlyScalar::kI16: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case PlyScalar::kU16: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case PlyScalar::kI32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case PlyScalar::kU32: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case PlyScalar::kF32: { float v; std::memcpy(&v, p, 4); return v; }
    case PlyScalar::kF64: { double v; std::memcpy(&v, p, 8); return v; }
  }
  return 0;
}

bool is_float(PlyScalar t) { return t == PlyScalar::kF32 || t == PlyScalar::kF64; }

struct Field {
  PlyScalar type = PlyScalar::kF32;
  size_t offset = 0;
  bool present = false;
};

struct PlyLayout {
  uint64_t vertices = 0;
  uint64_t skip_bytes = 0;   // elements before the vertices (fixed-size ones only)
  size_t stride = 0;         // bytes per vertex
  uint64_t data_offset = 0;  // first byte after end_header
  Field x, y, z, red, green, blue, conf;
};

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};

PlyLayout read_header(FILE* f, const std::string& path) {
  PlyLayout L;
  char line[1024];
  auto next = [&](bool required) -> std::string {
    if (!std::fgets(line, sizeof line, f)) {
      if (required) throw file_error(path, "PLY header ends before end_header");
      return "";
    }
    std::string s = line;
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
  };
  if (next(true) != "ply") throw file_error(path, "not a PLY file (no 'ply' magic)");
  bool format_ok = false, in_vertex = false, vertex_seen = false;
  uint64_t elem_count = 0;
  size_t elem_bytes = 0;
  bool elem_has_list = false;
  std::string elem_name;
  auto close_element = [&]() {
    if (elem_name.empty() || vertex_seen) return;
    if (elem_has_list)
      throw file_error(path, "element '" + elem_name + "' before the vertices has list properties (not supported)");
    L.skip_bytes += elem_count * elem_bytes;
  };
  while (true) {
    const std::string s = next(true);
    std::istringstream is(s);
    std::string kw;
    is >> kw;
    if (kw == "format") {
      std::string fmt;
      is >> fmt;
      if (fmt != "binary_little_endian")
        throw file_error(path, "PLY format '" + fmt + "': only binary_little_endian is streamed");
      format_ok = true;
    } else if (kw == "element") {
      if (in_vertex) vertex_seen = true;
      close_element();
      std::string name;
      uint64_t n = 0;
      if (!(is >> name >> n)) throw file_error(path, "bad PLY element line: '" + s + "'");
      elem_name = name;
      elem_count = n;
      elem_bytes = 0;
      elem_has_list = false;
      in_vertex = !vertex_seen && name == "vertex";
      if (in_vertex) L.vertices = n;
    } else if (kw == "property") {
      std::string type, name;
      is >> type;
      if (type == "list") {
        if (in_vertex) throw file_error(path, "PLY vertex element has a list property (not supported)");
        elem_has_list = true;
        continue;
      }
      is >> name;
      PlyType pt;
      if (!parse_ply_type(type, &pt)) throw file_error(path, "unknown PLY property type '" + type + "'");
      const size_t bytes = size_t(pt.bytes);
      if (in_vertex) {
        Field fld{pt.scalar, L.stride, true};
        if (name == "x") L.x = fld;
        else if (name == "y") L.y = fld;
        else if (name == "z") L.z = fld;
        else if (name == "red" || name == "r" || name == "diffuse_red") L.red = fld;
        else if (name == "green" || name == "g" || name == "diffuse_green") L.green = fld;
        else if (name == "blue" || name == "b" || name == "diffuse_blue") L.blue = fld;
        else if (name == "confidence") L.conf = fld;
        L.stride += bytes;
      } else {
        elem_bytes += bytes;
      }
    } else if (kw == "end_header") {
      if (in_vertex) vertex_seen = true;
      else close_element();
      break;
    } else if (kw != "comment" && kw != "obj_info" && !kw.empty()) {
      throw file_error(path, "unexpected PLY header line: '" + s + "'");
    }
  }
  if (!format_ok) throw file_error(path, "PLY header has no format line");
  if (!vertex_seen) throw file_error(path, "PLY file has no vertex element");
  if (!L.x.present || !L.y.present || !L.z.present) throw file_error(path, "PLY vertices lack x, y or z");
  const long at = std::ftell(f);
  if (at < 0) throw file_error(path, "cannot read");
  L.data_offset = uint64_t(at);
  return L;
}

}  // namespace

void add_cloud(LodBuilder& builder, const Cloud& c, const std::string& what) {
  check_cloud(c, what);
  const bool colour = !c.colors.empty(), conf = !c.confidence.empty();
  builder.set_attributes(colour, conf);
  std::vector<LodPoint> batch;
  const size_t kBatch = size_t(1) << 20;
  batch.reserve(std::min(kBatch, c.size()));
  for (size_t i = 0; i < c.size(); ++i) {
    LodPoint p;
    p.x = c.positions[i].x();
    p.y = c.positions[i].y();
    p.z = c.positions[i].z();
    p.r = colour ? c.colors[i][0] : 128;
    p.g = colour ? c.colors[i][1] : 128;
    p.b = colour ? c.colors[i][2] : 128;
    p.confidence = conf ? quantize_unit(c.confidence[i]) : 0;
    batch.push_back(p);
    if (batch.size() == kBatch) {
      builder.add(batch.data(), batch.size());
      batch.clear();
    }
  }
  if (!batch.empty()) builder.add(batch.data(), batch.size());
}

bool is_binary_le_ply(const std::string& path) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) return false;
  char buf[512] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f.get());
  const std::string head(buf, n);
  return head.rfind("ply", 0) == 0 && head.find("format binary_little_endian") != std::string::npos;
}

uint64_t add_ply_streaming(LodBuilder& builder, const std::string& path, size_t batch) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw file_error(path, std::string("cannot open: ") + std::strerror(errno));
  const PlyLayout L = read_header(f.get(), path);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw file_error(path, std::string("cannot stat: ") + std::strerror(errno));
  const uint64_t need = L.data_offset + L.skip_bytes + L.vertices * L.stride;
  if (uint64_t(st.st_size) < need)
    throw file_error(path, "truncated: " + std::to_string(L.vertices) + " vertices need " + std::to_string(need) +
                               " bytes, the file has " + std::to_string(st.st_size));
  if (L.vertices == 0) throw file_error(path, "the PLY has no vertices");
  if (std::fseek(f.get(), long(L.data_offset + L.skip_bytes), SEEK_SET) != 0)
    throw file_error(path, "cannot seek to the vertex data");
  const bool colour = L.red.present && L.green.present && L.blue.present;
  builder.set_attributes(colour, L.conf.present);
  batch = std::max<size_t>(batch, 1);
  std::vector<uint8_t> raw(batch * L.stride);
  std::vector<LodPoint> pts(batch);
  auto colour_of = [](const uint8_t* v, const Field& fl) -> uint8_t {
    const double c = load(v + fl.offset, fl.type);
    return is_float(fl.type) ? quantize_unit(c) : clamp_byte(c);
  };
  for (uint64_t done = 0; done < L.vertices;) {
    const size_t n = size_t(std::min<uint64_t>(batch, L.vertices - done));
    if (std::fread(raw.data(), L.stride, n, f.get()) != n)
      throw file_error(path, "read failed at vertex " + std::to_string(done) + " (file changed or unreadable)");
    for (size_t i = 0; i < n; ++i) {
      const uint8_t* v = raw.data() + i * L.stride;
      LodPoint& p = pts[i];
      p.x = float(load(v + L.x.offset, L.x.type));
      p.y = float(load(v + L.y.offset, L.y.type));
      p.z = float(load(v + L.z.offset, L.z.type));
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "vertex %llu is not finite (%g, %g, %g)",
                      (unsigned long long)(done + i), double(p.x), double(p.y), double(p.z));
        throw file_error(path, buf);
      }
      p.r = colour ? colour_of(v, L.red) : 128;
      p.g = colour ? colour_of(v, L.green) : 128;
      p.b = colour ? colour_of(v, L.blue) : 128;
      if (L.conf.present) {
        const double c = load(v + L.conf.offset, L.conf.type);
        p.confidence = is_float(L.conf.type) ? quantize_unit(c) : clamp_byte(c);
      } else {
        p.confidence = 0;
      }
    }
    builder.add(pts.data(), n);
    done += n;
  }
  return L.vertices;
}

}  // namespace ffvo::map

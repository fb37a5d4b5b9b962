// Identifies the library in version reports (ffvo inspect, run manifests).
namespace ffvo {
const char* map_library_name() { return "ffvo_map"; }
}  // namespace ffvo

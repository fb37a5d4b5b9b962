// Identifies the library in version reports (ffvo inspect, run manifests).
namespace ffvo {
const char* postopt_library_name() { return "ffvo_postopt"; }
}  // namespace ffvo

// Identifies the library in version reports (ffvo inspect, run manifests).
namespace ffvo {
const char* model_library_name() { return "ffvo_model"; }
}  // namespace ffvo

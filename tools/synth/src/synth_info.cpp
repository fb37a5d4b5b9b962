// Identifies the library in version reports (ffvo inspect, run manifests).
namespace ffvo {
const char* synth_library_name() { return "ffvo_synth"; }
}  // namespace ffvo

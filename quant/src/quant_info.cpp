// Identifies the library in version reports (ffvo inspect, run manifests).
namespace ffvo {
const char* quant_library_name() { return "ffvo_quant"; }
}  // namespace ffvo

#include "ffvo/viewer/render_options.h"

#include "ffvo/runtime/error.h"

namespace ffvo::viewer {

ColourMode parse_colour_mode(const std::string& name) {
  if (name == "rgb") return ColourMode::kRgb;
  if (name == "height") return ColourMode::kHeight;
  if (name == "confidence") return ColourMode::kConfidence;
  if (name == "frame") return ColourMode::kFrame;
  if (name == "mono") return ColourMode::kMono;
  if (name == "chunk") return ColourMode::kChunk;
  throw Error("unknown colour mode '" + name + "' (use rgb, height, confidence, frame, mono or chunk)");
}

const char* colour_mode_name(ColourMode m) {
  switch (m) {
    case ColourMode::kRgb: return "rgb";
    case ColourMode::kHeight: return "height";
    case ColourMode::kConfidence: return "confidence";
    case ColourMode::kFrame: return "frame";
    case ColourMode::kMono: return "mono";
    case ColourMode::kChunk: return "chunk";
  }
  return "?";
}

}  // namespace ffvo::viewer

// The minimal ffvo::Pipeline program of docs/pipeline_api.md (the page shows this file; CI
// installs the project, builds this against the installed package and runs it): frames from
// a folder or a video in, a line per completed chunk while they come, final poses out.
#include <cstdio>
#include <exception>

#include "ffvo/pipeline/frame_source.h"
#include "ffvo/pipeline/pipeline.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s FRAMES MODEL.ffvo WORK_DIR\n", argv[0]);
    return 2;
  }
  try {
    auto frames = ffvo::open_frame_source(argv[1], ffvo::FrameSelection{});
    ffvo::PipelineOptions opt;
    opt.model_path = argv[2];
    opt.work_dir = argv[3];    // the chunks go to disk: memory stays bounded
    ffvo::Pipeline pipe(opt);  // width, chunk, overlap, confidence: the model's own
    std::fprintf(stderr, "settings: %s\n", pipe.settings().describe().c_str());
    pipe.on_chunk([](const ffvo::ChunkResult& c) {  // on the pipeline's worker thread
      std::printf("chunk %lld: frames %lld..%lld, poses %.3f s after its last frame\n", (long long)c.chunk,
                  (long long)c.begin, (long long)c.end - 1, c.latency_s);
    });
    for (int64_t i = 0; i < frames->size(); ++i) {
      ffvo::model::RgbImage img = frames->read(i);
      ffvo::FrameView view;
      view.data = img.rgb.data();
      view.width = img.width;
      view.height = img.height;
      pipe.push(view, frames->timestamp(i));
    }
    const ffvo::PipelineResult& r = pipe.finish();  // loops closed, pose graph solved
    for (size_t i = 0; i < r.poses.size(); ++i) {
      const Eigen::Vector3d t = r.poses.poses[i].translation();
      std::printf("frame %zu at %.3f s: camera at %.4f %.4f %.4f\n", i, r.poses.timestamps[i], t.x(), t.y(), t.z());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

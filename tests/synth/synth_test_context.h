// One OSMesa context for the whole test binary (creating one per test costs time).
#pragma once
#include "ffvo/viewer/offscreen_context.h"

inline ffvo::gl::OffscreenContext& synth_test_context() {
  static ffvo::gl::OffscreenContext ctx;
  ctx.make_current();
  return ctx;
}

// ffvo::Pipeline's results as Python dicts of numpy arrays (the GIL must be held).
#pragma once
#include <pybind11/pybind11.h>

#include "ffvo/pipeline/pipeline.h"

namespace ffvo::python {

pybind11::dict chunk_dict(const ChunkResult& r);
pybind11::dict result_dict(const PipelineResult& r);
// Moves the cloud's buffers into the arrays (no copy).
pybind11::dict map_dict(FusedMap&& m);
pybind11::dict settings_dict(const model::RunSettings& s);
pybind11::dict stats_dict(const PipelineStats& s);

}  // namespace ffvo::python

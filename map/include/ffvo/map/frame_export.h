// One frame's filtered point map moved to the world frame, unfused: for inspecting what a
// single frame contributes (write it with write_cloud).
#pragma once
#include "ffvo/map/cloud.h"
#include "ffvo/map/point_filter.h"
#include "ffvo/map/point_map.h"

namespace ffvo::map {

Cloud frame_world_cloud(const PointMapView& frame, const FilterOptions& filter = {});

}  // namespace ffvo::map

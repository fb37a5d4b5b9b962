// Point-cloud files through Open3D: binary PLY (x y z, red green blue, confidence, frame) and
// PCD. Written under a temporary name and renamed when complete, like every output.
#pragma once
#include <string>

#include "ffvo/map/cloud.h"

namespace ffvo::map {

// The format follows the extension (.ply or .pcd; anything else is an error naming the path).
void write_cloud(const std::string& path, const Cloud& cloud);
// Reads a .ply or .pcd; throws ffvo::Error naming the path when it is missing, unreadable or
// has no points. Attributes the file lacks stay empty.
Cloud read_cloud(const std::string& path);

// Open3D's statistical outlier removal: drops points whose mean distance to their nb_neighbors
// nearest neighbours is above mean + std_ratio * stddev over the cloud. Keeps attributes.
Cloud remove_statistical_outliers(const Cloud& cloud, int nb_neighbors, double std_ratio);

}  // namespace ffvo::map
